// What a weights file asks for: the compiled spec's shape from its metadata (or the user's flags).
// Apart from the models, so that hallucinate-embed builds without them.
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include <hallucinate/io/metadata.hpp>
#include <hallucinate/io/safetensors.hpp>

#include "table1.hpp"
#include "weights.hpp"

namespace hallucinate::cli {

std::string describe(const ModelShape& s) {
  std::string g = std::to_string(s.gamma_num) + (s.gamma_den == 1 ? "" : "/" + std::to_string(s.gamma_den));
  std::string head;
  if (s.head == HeadKind::laplace) head = ", laplace head";
  if (s.head == HeadKind::laplace_mixture) head = ", mixture of " + std::to_string(s.components) + " laplace";
  if (s.depth != 4) head += ", " + std::to_string(s.depth) + " levels";
  if (s.width != 16) head += ", " + std::to_string(s.width) + " channels at the first level";
  if (s.storage == StorageKind::fp16) head += ", fp16 weights";
  if (s.storage == StorageKind::int8) head += ", int8 weights";
  return std::to_string(s.beams) + " beams, skip " + (s.skip == Skip::add ? "add" : "none") + ", gamma " + g + head;
}

bool parse_gamma(const std::string& text, int& num, int& den) {
  double g = 0;
  if (!io::detail::parse_ratio(text, g)) return false;
  return table1_gamma_of(g, num, den);
}

bool read_model_shape(const io::SafetensorsView& file, const std::string& path, const ShapeFlags& flags,
                      ModelShape& shape, RiskLevels& default_levels, std::string& error) {
  char value[64];
  std::size_t length = 0;
  auto meta = [&](const char* key) -> std::optional<std::string> {
    if (!file.metadata(key, value, sizeof value, length)) return std::nullopt;
    return std::string(value, length);
  };
  const char* hint = " (a bare state_dict carries no metadata: give --beams 126|128 --skip add|none --gamma G)";

  if (flags.beams) {
    shape.beams = *flags.beams;
  } else if (auto b = meta("beams")) {
    shape.beams = std::atoi(b->c_str());
  } else {
    error = "weights '" + path + "' do not say how many beams the model takes" + hint;
    return false;
  }
  if (flags.skip) {
    shape.skip = *flags.skip;
  } else if (auto s = meta("skip")) {
    if (*s != "add" && *s != "none") {
      error = "weights '" + path + "': metadata skip = '" + *s + "'; expected add or none";
      return false;
    }
    shape.skip = *s == "add" ? Skip::add : Skip::none;
  } else {
    error = "weights '" + path + "' do not say whether the model has skip connections" + hint;
    return false;
  }
  std::optional<std::string> gamma = flags.gamma ? flags.gamma : meta("gamma");
  if (!gamma) {
    error = "weights '" + path + "' do not give the model's gamma" + hint;
    return false;
  }
  if (!parse_gamma(*gamma, shape.gamma_num, shape.gamma_den)) {
    error = "weights '" + path + "': gamma '" + *gamma + "' is not one of Table I's (1/2, 1, 2, 4)";
    return false;
  }
  if (auto h = meta("head")) {
    if (*h == "laplace") {
      shape.head = HeadKind::laplace;
    } else if (*h == "laplace_mixture") {
      shape.head = HeadKind::laplace_mixture;
      const auto k = meta("components");
      shape.components = k ? std::atoi(k->c_str()) : 0;
      if (shape.components < 2) {
        error = "weights '" + path + "': a laplace_mixture head needs metadata components >= 2";
        return false;
      }
    } else if (*h != "point") {
      error = "weights '" + path + "': metadata head = '" + *h + "'; expected point, laplace or laplace_mixture";
      return false;
    }
  }
  if (auto c = meta("channels"); c && shape.head != HeadKind::point) {
    int list[8], n = 0;
    if (!io::detail::parse_int_list(*c, list, 8, n)) {
      error = "weights '" + path + "': metadata channels = '" + *c + "' is not a list of numbers";
      return false;
    }
    shape.depth = n;  // which compiled spec; the loader then checks every channel count against it
    shape.width = n > 0 ? list[0] : 0;
  }
  if (auto w = meta("weight_storage")) {
    if (*w == "fp16") {
      shape.storage = StorageKind::fp16;
    } else if (*w == "int8") {
      shape.storage = StorageKind::int8;
    } else {
      error = "weights '" + path + "': metadata weight_storage = '" + *w + "'; expected fp16 or int8";
      return false;
    }
  }
  if (auto r = meta("default_risk")) {
    double a = 0;
    if (shape.head == HeadKind::point || !io::detail::parse_number(*r, a) || !(a >= 0.001 && a <= 0.999)) {
      error = "weights '" + path + "': metadata default_risk = '" + *r +
              "'; a distributional head's probability in [0.001, 0.999] expected";
      return false;
    }
    default_levels.risk = static_cast<float>(a);
  }
  if (auto f = meta("default_far")) {
    const std::string what = "weights '" + path + "': metadata default_far";
    if (shape.head == HeadKind::point) {
      error = what + " = '" + *f + "': a far risk level needs a distributional head";
      return false;
    }
    if (!parse_far(*f, what.c_str(), default_levels, error)) return false;
    if (default_levels.far() && default_levels.far_risk < default_levels.risk) {
      char risk[32];
      std::snprintf(risk, sizeof risk, "%g", double(default_levels.risk));
      error = what + " = '" + *f + "': its level must be at least default_risk " + risk;
      return false;
    }
  }
  return true;
}

}  // namespace hallucinate::cli

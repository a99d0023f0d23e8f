#include "weights.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include <unistd.h>

#include <hallucinate/io/metadata.hpp>
#include <hallucinate/io/safetensors.hpp>

#include "table1.hpp"

#ifndef HALLUCINATE_SOURCE_WEIGHTS
#define HALLUCINATE_SOURCE_WEIGHTS "weights/default.safetensors"
#endif

namespace hallucinate::cli {

std::string describe(const ModelShape& s) {
  std::string g = std::to_string(s.gamma_num) + (s.gamma_den == 1 ? "" : "/" + std::to_string(s.gamma_den));
  std::string head;
  if (s.head == HeadKind::laplace) head = ", laplace head";
  if (s.head == HeadKind::laplace_mixture) head = ", mixture of " + std::to_string(s.components) + " laplace";
  if (s.depth != 4) head += ", " + std::to_string(s.depth) + " levels";
  return std::to_string(s.beams) + " beams, skip " + (s.skip == Skip::add ? "add" : "none") + ", gamma " + g + head;
}

std::unique_ptr<Model> make_model(const ModelShape& shape, std::string& error) {
  std::unique_ptr<Model> m = make_family_model<SpecFamily::heads>(shape);
  if (!m) m = make_family_model<SpecFamily::authors_add>(shape);
  if (!m) m = make_family_model<SpecFamily::authors_none>(shape);
  if (!m) m = make_family_model<SpecFamily::paper_add>(shape);
  if (!m) m = make_family_model<SpecFamily::paper_none>(shape);
  if (m) return m;
  if (shape.head != HeadKind::point)
    error = "no compiled network for " + describe(shape) +
            " (distributional heads: 126 beams, skip add, gamma 2, laplace or a mixture of 2; the mixture also "
            "with 5 levels, channels 16,32,64,128,256)";
  else
    error = "no compiled network for " + describe(shape) + " (Table I: 126 or 128 beams, skip add|none, gamma " +
            table1_gammas_text + ")";
  return m;
}

bool parse_gamma(const std::string& text, int& num, int& den) {
  double g = 0;
  if (!io::detail::parse_ratio(text, g)) return false;
  return table1_gamma_of(g, num, den);
}

namespace {
bool exists(const std::string& path) { return std::ifstream(path).good(); }
}  // namespace

std::string default_weights_path(const char* argv0) {
  if (const char* env = std::getenv("HALLUCINATE_WEIGHTS"); env != nullptr && *env != '\0') return env;
  // An installed program finds the installed model relative to itself: PREFIX/bin/../share/hallucinate.
  std::string self = argv0 ? argv0 : "";
  std::vector<char> buf(4096);
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (n > 0) self.assign(buf.data(), static_cast<std::size_t>(n));
  const std::size_t slash = self.find_last_of('/');
  if (slash != std::string::npos) {
    const std::string installed = self.substr(0, slash) + "/../share/hallucinate/default.safetensors";
    if (exists(installed)) return installed;
  }
  return HALLUCINATE_SOURCE_WEIGHTS;
}

std::unique_ptr<Model> load_model(const std::string& path, const ShapeFlags& flags, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = "cannot read weights '" + path + "': " + std::strerror(errno);
    return nullptr;
  }
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  io::SafetensorsView file;
  if (const Status s = file.open(bytes.data(), bytes.size()); !s) {
    error = "weights '" + path + "': " + s.message();
    return nullptr;
  }
  // Before the metadata chooses a model: a damaged file must not pick one by its damaged settings.
  if (const Status s = io::verify_checksum(file); !s) {
    error = "weights '" + path + "': " + s.message();
    return nullptr;
  }
  char value[64];
  std::size_t length = 0;
  auto meta = [&](const char* key) -> std::optional<std::string> {
    if (!file.metadata(key, value, sizeof value, length)) return std::nullopt;
    return std::string(value, length);
  };
  const char* hint = " (a bare state_dict carries no metadata: give --beams 126|128 --skip add|none --gamma G)";

  ModelShape shape;
  if (flags.beams) {
    shape.beams = *flags.beams;
  } else if (auto b = meta("beams")) {
    shape.beams = std::atoi(b->c_str());
  } else {
    error = "weights '" + path + "' do not say how many beams the model takes" + hint;
    return nullptr;
  }
  if (flags.skip) {
    shape.skip = *flags.skip;
  } else if (auto s = meta("skip")) {
    if (*s != "add" && *s != "none") {
      error = "weights '" + path + "': metadata skip = '" + *s + "'; expected add or none";
      return nullptr;
    }
    shape.skip = *s == "add" ? Skip::add : Skip::none;
  } else {
    error = "weights '" + path + "' do not say whether the model has skip connections" + hint;
    return nullptr;
  }
  std::optional<std::string> gamma = flags.gamma ? flags.gamma : meta("gamma");
  if (!gamma) {
    error = "weights '" + path + "' do not give the model's gamma" + hint;
    return nullptr;
  }
  if (!parse_gamma(*gamma, shape.gamma_num, shape.gamma_den)) {
    error = "weights '" + path + "': gamma '" + *gamma + "' is not one of Table I's (1/2, 1, 2, 4)";
    return nullptr;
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
        return nullptr;
      }
    } else if (*h != "point") {
      error = "weights '" + path + "': metadata head = '" + *h + "'; expected point, laplace or laplace_mixture";
      return nullptr;
    }
  }
  if (auto c = meta("channels"); c && shape.head != HeadKind::point) {
    int list[8], n = 0;
    if (!io::detail::parse_int_list(*c, list, 8, n)) {
      error = "weights '" + path + "': metadata channels = '" + *c + "' is not a list of numbers";
      return nullptr;
    }
    shape.depth = n;  // which compiled spec; the loader then checks every channel count against it
  }
  float default_risk = 0.5f;
  if (auto r = meta("default_risk")) {
    double a = 0;
    if (shape.head == HeadKind::point || !io::detail::parse_number(*r, a) || !(a >= 0.001 && a <= 0.999)) {
      error = "weights '" + path + "': metadata default_risk = '" + *r +
              "'; a distributional head's probability in [0.001, 0.999] expected";
      return nullptr;
    }
    default_risk = static_cast<float>(a);
  }
  std::unique_ptr<Model> model = make_model(shape, error);
  if (!model) {
    error = "weights '" + path + "': " + error;
    return nullptr;
  }
  if (const Status s = model->load(bytes.data(), bytes.size()); !s) {
    error = "weights '" + path + "' do not fit a network of " + describe(shape) + ": " + s.message();
    return nullptr;
  }
  model->set_default_risk(default_risk);
  return model;
}

}  // namespace hallucinate::cli

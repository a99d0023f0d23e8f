// hallucinate-embed WEIGHTS.safetensors OUT.hpp [--name IDENTIFIER] [--network]
// Writes a header defining `IDENTIFIER` (an aligned constexpr byte array) and `IDENTIFIER_size`, to be
// loaded with hallucinate::io::load_safetensors(IDENTIFIER, IDENTIFIER_size, net). The file is checked
// first so that a broken file never becomes a header.
// --network: the file is loaded into the compiled spec its metadata names (float, fp16 or int8 weights,
// layers/weight_storage.hpp) and the header defines `IDENTIFIER`, a const hallucinate::Network of
// type IDENTIFIER_spec built at compile time from the folded layers' arrays: it lives in read-only
// memory (flash) and needs no loader and no RAM copy of the weights.
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <hallucinate/io/load.hpp>
#include <hallucinate/io/safetensors.hpp>

#include "table1.hpp"
#include "weights.hpp"

namespace {

int fail(const std::string& message) {
  std::fprintf(stderr, "hallucinate-embed: %s\n", message.c_str());
  return 1;
}

bool is_identifier(const std::string& s) {
  if (s.empty() || (s[0] >= '0' && s[0] <= '9')) return false;
  for (char c : s)
    if (!(c == '_' || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'))) return false;
  return true;
}

bool read_all(const char* path, std::vector<unsigned char>& bytes) {
  std::FILE* f = std::fopen(path, "rb");
  if (!f) return false;
  unsigned char buffer[65536];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) bytes.insert(bytes.end(), buffer, buffer + n);
  const bool ok = !std::ferror(f);
  std::fclose(f);
  return ok;
}

using namespace hallucinate;

template <class List>
std::string int_list(const char* name) {
  std::string s = std::string("hallucinate::") + name + "<";
  for (std::size_t i = 0; i < List::values.size(); ++i) s += (i ? ", " : "") + std::to_string(List::values[i]);
  return s + ">";
}

template <class G>
std::string ratio_text() {
  return "std::ratio<" + std::to_string(G::num) + ", " + std::to_string(G::den) + ">";
}

// S spelt out, so the header needs no alias of ours: the spec's own lists, head, scalar and storage.
template <class S>
std::string spec_text() {
  using H = typename S::head;
  std::string channels = "hallucinate::Channels<", enc = "hallucinate::EncoderPaddings<",
              dec = "hallucinate::DecoderPaddings<", out = "hallucinate::OutputPaddings<";
  for (int l = 0; l < S::depth; ++l) {
    const std::string sep = l ? ", " : "";
    channels += sep + std::to_string(S::out_channels(l));
    enc += sep + std::to_string(S::padding(l));
    dec += sep + std::to_string(S::padding(S::depth + l));
    out += sep + std::to_string(S::output_padding(S::depth + l));
  }
  std::string head = ratio_text<typename S::gamma>();  // a point head is given by its gamma alone
  if (H::kind == HeadKind::laplace) head = "hallucinate::LaplaceHead<" + head + ">";
  if (H::kind == HeadKind::laplace_mixture)
    head = "hallucinate::LaplaceMixtureHead<" + std::to_string(H::components) + ", " + head + ">";
  const std::string scalar = std::is_same<typename S::scalar, float>::value ? "float" : "double";
  const std::string storage = std::is_same<typename S::weight_storage, Fp16>::value   ? "hallucinate::Fp16"
                              : std::is_same<typename S::weight_storage, Int8>::value ? "hallucinate::Int8"
                                                                                       : scalar;
  return "hallucinate::Spec<" + std::to_string(S::beams) + ", " + channels + ">, " + enc + ">, " + dec + ">, " + out +
         ">, " + std::to_string(S::kernel) + ", " + std::to_string(S::stride) + ", hallucinate::Skip::" +
         (S::skip == Skip::add ? "add" : "none") + ", " + head + ", " + scalar + ", hallucinate::Boundary::" +
         (S::ring ? "circular" : "zero_padding") + ", " + std::to_string(S::trained_beams) + ", " + storage + ">";
}

// Exact in C++ source: hex floats.
void put_scalar(std::FILE* f, double v, bool is_float) { std::fprintf(f, is_float ? "%af," : "%a,", v); }

template <class T, std::size_t N>
void put_array(std::FILE* f, const std::array<T, N>& a) {
  std::fprintf(f, "{{");
  for (std::size_t i = 0; i < N; ++i) {
    if (i % 8 == 0) std::fprintf(f, "\n    ");
    if constexpr (std::is_floating_point<T>::value) put_scalar(f, static_cast<double>(a[i]), sizeof(T) == 4);
    else std::fprintf(f, "%d,", static_cast<int>(a[i]));
  }
  std::fprintf(f, "}}");
}
template <class T, std::size_t N>
void put_weights(std::FILE* f, const std::array<T, N>& w) { put_array(f, w); }
template <class T, std::size_t N>
void put_weights(std::FILE* f, const Fp16Weights<T, N>& w) {
  std::fprintf(f, "{");
  put_array(f, w.bits);
  std::fprintf(f, "}");
}
template <class T, std::size_t N, int Out>
void put_weights(std::FILE* f, const Int8Weights<T, N, Out>& w) {
  std::fprintf(f, "{");
  put_array(f, w.values);
  std::fprintf(f, ", ");
  put_array(f, w.scale);
  std::fprintf(f, "}");
}

template <class S>
bool write_network(std::FILE* f, const std::string& source, const std::string& name,
                   const unsigned char* bytes, std::size_t size, std::string& error) {
  auto net = std::make_unique<Network<S>>();
  const Status s = io::load_safetensors(bytes, size, *net);
  if (!s) {
    error = source + ": " + s.message();
    return false;
  }
  std::fprintf(f,
               "// Generated by hallucinate-embed --network from %s (%s weights). Do not edit.\n"
               "#pragma once\n#include <ratio>\n\n#include <hallucinate/network.hpp>\n\n"
               "using %s_spec = %s;\n"
               "inline const hallucinate::Network<%s_spec> %s = hallucinate::NetworkWriter::constant<%s_spec>(\n  ",
               source.c_str(), weight_storage_name<typename S::weight_storage>(), name.c_str(), spec_text<S>().c_str(),
               name.c_str(), name.c_str(), name.c_str());
  put_scalar(f, static_cast<double>(net->max_range()), std::is_same<typename S::scalar, float>::value);
  // The weights' risk calibration (risk_calibration.hpp), its knots as the loader checked them.
  if (const auto& c = net->risk_calibration(); !c.identity()) {
    using C = std::decay_t<decltype(c)>;
    std::array<double, C::capacity> asked{}, model{};
    for (int j = 0; j < c.knots(); ++j) {
      asked[std::size_t(j)] = c.asked_knot(j);
      model[std::size_t(j)] = c.belief_knot(j);
    }
    std::fprintf(f, "\n  hallucinate::RiskCalibration<%s>::constant(%d, ",
                 std::is_same<typename S::scalar, float>::value ? "float" : "double", c.knots());
    put_array(f, asked);
    std::fprintf(f, ", ");
    put_array(f, model);
    std::fprintf(f, "),");
  }
  for_each_layer<S>([&](auto index) {
    constexpr int l = decltype(index)::value;
    const auto& layer = net->template layer<l>();
    std::fprintf(f, "\n  hallucinate::Network<%s_spec>::layer_type<%d>{", name.c_str(), l);
    put_weights(f, layer.weight);
    std::fprintf(f, ", ");
    put_array(f, layer.bias);
    std::fprintf(f, "}%s", l + 1 < S::layers ? "," : "");
  });
  std::fprintf(f, ");\n");
  return true;
}

// The spec the file's metadata names, among every spec the tools compile.
bool write_network_for(std::FILE* f, const std::string& source, const std::string& name,
                       const std::vector<unsigned char>& bytes, std::string& error) {
  io::SafetensorsView view;
  if (const Status s = view.open(bytes.data(), bytes.size()); !s) {
    error = source + ": " + s.message();
    return false;
  }
  cli::ModelShape shape;
  cli::RiskLevels levels;  // not compiled in: a program sets its own scan::Options
  if (!cli::read_model_shape(view, source, {}, shape, levels, error)) return false;
  bool ok = false, found = false;
  auto write = [&](auto spec) {
    found = true;
    ok = write_network<decltype(spec)>(f, source, name, bytes.data(), bytes.size(), error);
  };
  using cli::SpecFamily;
  if (!(cli::with_family_spec<SpecFamily::smaller_weights>(shape, write) ||
        cli::with_family_spec<SpecFamily::heads>(shape, write) ||
        cli::with_family_spec<SpecFamily::authors_add>(shape, write) ||
        cli::with_family_spec<SpecFamily::authors_none>(shape, write) ||
        cli::with_family_spec<SpecFamily::paper_add>(shape, write) ||
        cli::with_family_spec<SpecFamily::paper_none>(shape, write)))
    error = source + ": no compiled network for " + cli::describe(shape);
  return found && ok;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> positional;
  std::string name = "hallucinate_weights";
  bool network = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--name" && i + 1 < argc) {
      name = argv[++i];
    } else if (a == "--network") {
      network = true;
    } else if (a == "-h" || a == "--help") {
      std::printf("usage: hallucinate-embed WEIGHTS.safetensors OUT.hpp [--name IDENTIFIER] [--network]\n"
                  "  default: the file's bytes, for io::load_safetensors(IDENTIFIER, IDENTIFIER_size, net)\n"
                  "  --network: a const Network<IDENTIFIER_spec> IDENTIFIER made at compile time (weights in flash)\n");
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      return fail("unknown option '" + a + "' (usage: hallucinate-embed WEIGHTS.safetensors OUT.hpp [--name ID])");
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() != 2) return fail("expected an input file and an output header (see --help)");
  if (!is_identifier(name)) return fail("--name '" + name + "' is not a C++ identifier");

  std::vector<unsigned char> bytes;
  if (!read_all(positional[0].c_str(), bytes))
    return fail("cannot read '" + positional[0] + "': " + std::strerror(errno));
  hallucinate::io::SafetensorsView view;
  const hallucinate::Status s = view.open(bytes.data(), bytes.size());
  if (!s) return fail(positional[0] + ": " + s.message());

  const std::string out = positional[1], temp = out + ".tmp";
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (!f) return fail("cannot write '" + temp + "': " + std::strerror(errno));
  if (network) {
    std::string error;
    if (!write_network_for(f, positional[0], name, bytes, error)) {
      std::fclose(f);
      std::remove(temp.c_str());
      return fail(error);
    }
  } else {
  std::fprintf(f,
               "// Generated by hallucinate-embed from %s (%zu bytes, %zu tensors). Do not edit.\n"
               "#pragma once\n#include <cstddef>\n\n"
               "alignas(16) inline constexpr unsigned char %s[] = {\n",
               positional[0].c_str(), bytes.size(), view.tensor_count(), name.c_str());
  for (std::size_t i = 0; i < bytes.size(); ++i)
    std::fprintf(f, "%s0x%02x,%s", i % 16 == 0 ? "  " : "", bytes[i], i % 16 == 15 ? "\n" : "");
  std::fprintf(f, "\n};\ninline constexpr std::size_t %s_size = sizeof(%s);\n", name.c_str(), name.c_str());
  }
  const bool written = !std::ferror(f);
  if (std::fclose(f) != 0 || !written) {
    std::remove(temp.c_str());
    return fail("cannot write '" + temp + "'");
  }
  if (std::rename(temp.c_str(), out.c_str()) != 0) {
    std::remove(temp.c_str());
    return fail("cannot rename '" + temp + "' to '" + out + "': " + std::strerror(errno));
  }
  return 0;
}

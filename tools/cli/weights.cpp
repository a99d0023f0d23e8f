#include "weights.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include <unistd.h>

#include <hallucinate/io/metadata.hpp>
#include <hallucinate/layers/isa.hpp>
#include <hallucinate/io/safetensors.hpp>

#include "table1.hpp"

#ifndef HALLUCINATE_SOURCE_WEIGHTS
#define HALLUCINATE_SOURCE_WEIGHTS "weights/default.safetensors"
#endif

namespace hallucinate::cli {

std::unique_ptr<Model> make_model(const ModelShape& shape, std::string& error) {
  std::unique_ptr<Model> m = make_family_model<SpecFamily::heads>(shape);
  if (!m) m = make_family_model<SpecFamily::authors_add>(shape);
  if (!m) m = make_family_model<SpecFamily::authors_none>(shape);
  if (!m) m = make_family_model<SpecFamily::paper_add>(shape);
  if (!m) m = make_family_model<SpecFamily::paper_none>(shape);
  if (!m) m = make_family_model<SpecFamily::smaller_weights>(shape);
  if (m) return m;
  if (shape.storage != StorageKind::scalar) {
    error = "no compiled network for " + describe(shape) +
            " (fp16 and int8 weights: the paper's configuration, 126 beams, skip add, gamma 2; and the shipped "
            "mixture of 2 laplace with 5 levels, channels 16,32,64,128,256)";
    return m;
  }
  if (shape.head != HeadKind::point)
    error = "no compiled network for " + describe(shape) +
            " (distributional heads: 126 beams, skip add, gamma 2, laplace or a mixture of 2; the mixture also "
            "with 5 levels, channels 16,32,64,128,256 or 32,64,128,256,512)";
  else
    error = "no compiled network for " + describe(shape) + " (Table I: 126 or 128 beams, skip add|none, gamma " +
            table1_gammas_text + ")";
  return m;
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
  // Every tool loads its model here: a HALLUCINATE_ISA the network would ignore is refused once.
  if (const char* problem = simd::isa_request_problem()) {
    error = problem;
    return nullptr;
  }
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
  ModelShape shape;
  RiskLevels default_levels;
  if (!read_model_shape(file, path, flags, shape, default_levels, error)) return nullptr;
  std::unique_ptr<Model> model = make_model(shape, error);
  if (!model) {
    error = "weights '" + path + "': " + error;
    return nullptr;
  }
  if (const Status s = model->load(bytes.data(), bytes.size()); !s) {
    error = "weights '" + path + "' do not fit a network of " + describe(shape) + ": " + s.message();
    return nullptr;
  }
  model->set_default_levels(default_levels);
  return model;
}

}  // namespace hallucinate::cli

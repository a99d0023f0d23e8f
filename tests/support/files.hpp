// Test helpers: whole-file reads and the golden io files (inputs and PyTorch outputs).
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <hallucinate/io/safetensors.hpp>

namespace hallucinate::test {

inline std::vector<unsigned char> read_file(const std::string& path) {
  std::vector<unsigned char> bytes;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error("cannot open " + path);
  unsigned char buffer[65536];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) bytes.insert(bytes.end(), buffer, buffer + n);
  std::fclose(f);
  return bytes;
}

inline void write_file(const std::string& path, const std::vector<unsigned char>& bytes) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write " + path);
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
}

inline std::string golden_dir() { return HALLUCINATE_GOLDEN_DIR; }
inline std::string golden(const std::string& name) { return golden_dir() + "/" + name; }

// A [count, beams] tensor of a safetensors file, as doubles.
struct Matrix {
  int rows = 0, cols = 0;
  std::vector<double> values;
  const double* row(int r) const { return values.data() + static_cast<std::size_t>(r) * cols; }
};

inline Matrix tensor(const io::SafetensorsView& file, const char* name) {
  io::TensorInfo t;
  if (!file.find(name, t) || t.rank != 2) throw std::runtime_error(std::string("no 2-D tensor ") + name);
  Matrix m;
  m.rows = static_cast<int>(t.shape[0]);
  m.cols = static_cast<int>(t.shape[1]);
  m.values.resize(t.elements());
  for (std::size_t i = 0; i < m.values.size(); ++i) m.values[i] = t.value(i);
  return m;
}

struct GoldenIO {
  Matrix inputs, outputs;
};

inline GoldenIO load_io(const std::string& config) {
  const auto bytes = read_file(golden(config + ".io.safetensors"));
  io::SafetensorsView file;
  const Status s = file.open(bytes.data(), bytes.size());
  if (!s) throw std::runtime_error(s.message());
  return {tensor(file, "inputs"), tensor(file, "outputs")};
}

}  // namespace hallucinate::test

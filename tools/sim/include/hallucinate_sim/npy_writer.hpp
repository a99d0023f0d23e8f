// Writers for NumPy .npy (version 1.0, C order) and the authors' text format
// (one scan per line, values separated by spaces; "nan" and "inf" as Python's float() reads them).
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace hallucinate::sim {

// Header of an array of `rows` x `cols` (cols == 0: one-dimensional of length rows).
inline std::string npy_header(const char* descr, std::size_t rows, std::size_t cols) {
  std::string dict = std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': (" +
                     std::to_string(rows) + (cols ? ", " + std::to_string(cols) + ")" : ",)") + ", }";
  // Magic (6) + version (2) + length (2) + dict + padding + '\n' must be a multiple of 64.
  const std::size_t unpadded = 10 + dict.size() + 1;
  dict.append((64 - unpadded % 64) % 64, ' ');
  dict.push_back('\n');
  std::string h("\x93NUMPY\x01\x00", 8);
  h.push_back(static_cast<char>(dict.size() & 0xFF));
  h.push_back(static_cast<char>(dict.size() >> 8));
  return h + dict;
}

template <class T>
inline void write_npy(std::ostream& out, const char* descr, const std::vector<T>& data, std::size_t rows, std::size_t cols) {
  static_assert(sizeof(T) == 4, "float32 / int32 only");
  const std::string h = npy_header(descr, rows, cols);
  out.write(h.data(), static_cast<std::streamsize>(h.size()));
  // Little-endian hosts only (x86-64, aarch64): the raw bytes are already '<f4' / '<i4'.
  out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size() * sizeof(T)));
}

inline void write_text_row(std::ostream& out, const float* v, std::size_t n) {
  char buf[32];
  for (std::size_t i = 0; i < n; ++i) {
    if (i) out.put(' ');
    if (std::isnan(v[i])) {
      out << "nan";
    } else if (std::isinf(v[i])) {
      out << (v[i] > 0 ? "inf" : "-inf");
    } else {
      const auto res = std::to_chars(buf, buf + sizeof buf, v[i]);  // shortest round-trip form
      out.write(buf, res.ptr - buf);
    }
  }
  out.put('\n');
}

}  // namespace hallucinate::sim

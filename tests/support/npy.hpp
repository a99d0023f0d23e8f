// Writing .npy files in tests: as numpy writes them (version 1.0), with a chosen descr and shape text,
// optionally cut short by `drop` bytes.
#pragma once

#include <doctest/doctest.h>

#include <cstdio>
#include <string>

namespace test {

// A .npy file as numpy writes it (version 1.0), with a chosen descr and shape text.
inline void write_npy(const std::string& path, const std::string& descr, const std::string& shape, const void* data,
               std::size_t bytes, std::size_t drop = 0) {
  std::string dict = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  dict.append((64 - (10 + dict.size() + 1) % 64) % 64, ' ');
  dict += '\n';
  std::string head("\x93NUMPY\x01\x00", 8);
  head += static_cast<char>(dict.size() & 0xff);
  head += static_cast<char>(dict.size() >> 8);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  REQUIRE(f);
  std::fwrite(head.data(), 1, head.size(), f);
  std::fwrite(dict.data(), 1, dict.size(), f);
  std::fwrite(data, 1, bytes - drop, f);
  std::fclose(f);
}

}  // namespace test

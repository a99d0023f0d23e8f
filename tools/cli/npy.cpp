#include "npy.hpp"

#include <cstdint>
#include <cstring>

namespace hallucinate::cli {

namespace {

// The text after `'key':` in the header dict, with leading spaces skipped; empty if absent.
std::string_view value_of(std::string_view dict, std::string_view key) {
  const std::string quoted = "'" + std::string(key) + "'";
  std::size_t at = dict.find(quoted);
  if (at == std::string_view::npos) return {};
  at = dict.find(':', at + quoted.size());
  if (at == std::string_view::npos) return {};
  ++at;
  while (at < dict.size() && dict[at] == ' ') ++at;
  return dict.substr(at);
}

// "(3, 126)" / "(126,)" -> dimensions; false on anything else (more than 2 dimensions included).
bool parse_shape(std::string_view v, std::uint64_t dims[2], int& rank) {
  if (v.empty() || v[0] != '(') return false;
  rank = 0;
  std::size_t i = 1;
  while (true) {
    while (i < v.size() && v[i] == ' ') ++i;
    if (i < v.size() && v[i] == ')') return true;
    if (i >= v.size() || v[i] < '0' || v[i] > '9' || rank == 2) return false;
    std::uint64_t d = 0;
    while (i < v.size() && v[i] >= '0' && v[i] <= '9') {
      d = d * 10 + static_cast<std::uint64_t>(v[i++] - '0');
      if (d > (1ull << 40)) return false;
    }
    dims[rank++] = d;
    while (i < v.size() && v[i] == ' ') ++i;
    if (i < v.size() && v[i] == ',') ++i;
  }
}

}  // namespace

bool read_npy(std::string_view bytes, std::vector<float>& values, int& rows, int& cols, std::string& error) {
  if (bytes.size() < 10 || bytes.substr(0, 6) != std::string_view("\x93NUMPY", 6)) {
    error = "not a .npy file (no \\x93NUMPY magic)";
    return false;
  }
  const auto byte = [&](std::size_t i) { return static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[i])); };
  const int major = static_cast<int>(byte(6));
  std::size_t header_start = 10;
  std::uint64_t header_length = byte(8) | byte(9) << 8;
  if (major == 2 || major == 3) {
    if (bytes.size() < 12) {
      error = ".npy file truncated in its header";
      return false;
    }
    header_length = byte(8) | byte(9) << 8 | byte(10) << 16 | byte(11) << 24;
    header_start = 12;
  } else if (major != 1) {
    error = ".npy version " + std::to_string(major) + " is not supported (1, 2 or 3 expected)";
    return false;
  }
  if (header_length > bytes.size() - header_start) {
    error = ".npy header runs past the end of the file (truncated?)";
    return false;
  }
  const std::string_view dict = bytes.substr(header_start, static_cast<std::size_t>(header_length));
  const std::string_view descr = value_of(dict, "descr");
  std::size_t item = 0;
  if (descr.substr(0, 5) == "'<f4'") item = 4;
  else if (descr.substr(0, 5) == "'<f8'") item = 8;
  else {
    const std::size_t end = descr.find(',');
    error = ".npy dtype " + std::string(descr.substr(0, end == std::string_view::npos ? 12 : end)) +
            " is not supported: little-endian float32 ('<f4') or float64 ('<f8') expected";
    return false;
  }
  if (value_of(dict, "fortran_order").substr(0, 5) != "False") {
    error = ".npy array is in Fortran order; C order expected";
    return false;
  }
  std::uint64_t dims[2] = {0, 0};
  int rank = 0;
  if (!parse_shape(value_of(dict, "shape"), dims, rank) || rank == 0) {
    error = ".npy shape is not [count, N] or [N]";
    return false;
  }
  const std::uint64_t r = rank == 2 ? dims[0] : 1, c = rank == 2 ? dims[1] : dims[0];
  const std::uint64_t data_bytes = r * c * item;
  const std::size_t data_start = header_start + static_cast<std::size_t>(header_length);
  if (c == 0 || c > 1000000 || r > 100000000 || data_bytes != bytes.size() - data_start) {
    error = ".npy data holds " + std::to_string(bytes.size() - data_start) + " bytes but the header says [" +
            std::to_string(r) + ", " + std::to_string(c) + "] of " + std::to_string(item) + "-byte floats";
    return false;
  }
  rows = static_cast<int>(r), cols = static_cast<int>(c);
  values.resize(static_cast<std::size_t>(r * c));
  const char* data = bytes.data() + data_start;
  for (std::size_t i = 0; i < values.size(); ++i) {
    // Little-endian hosts only, as the files themselves are '<'.
    if (item == 4) {
      std::memcpy(&values[i], data + 4 * i, 4);
    } else {
      double d;
      std::memcpy(&d, data + 8 * i, 8);
      values[i] = static_cast<float>(d);
    }
  }
  return true;
}

std::string write_npy(const float* values, int rows, int cols) {
  std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(rows) + ", " +
                     std::to_string(cols) + "), }";
  // magic (6) + version (2) + length (2) + dict + '\n' padded to a multiple of 64, as NumPy does.
  dict.append((64 - (10 + dict.size() + 1) % 64) % 64, ' ');
  dict.push_back('\n');
  std::string out("\x93NUMPY\x01\x00", 8);
  out.push_back(static_cast<char>(dict.size() & 0xFF));
  out.push_back(static_cast<char>(dict.size() >> 8));
  out += dict;
  out.append(reinterpret_cast<const char*>(values), static_cast<std::size_t>(rows) * cols * sizeof(float));
  return out;
}

}  // namespace hallucinate::cli

// Training data: .npy pairs from the simulator (x = raw laser in metres with NaN / +inf as a sensor
// gives them, y = ground truth in metres), preprocessed exactly as the run-time front end treats a
// scan with the authors' preset: NaN and +inf -> max range, / max range, clamp to [0, 1]; and the
// target y = min(x, y) (an obstacle the laser sees is never farther than the laser says).
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "../status.hpp"

namespace hallucinate::train {

struct NpyArray {
  std::size_t rows = 0, cols = 0;
  std::vector<double> values;  // row-major
};

namespace detail {
inline bool dict_value(const std::string& dict, const char* key, std::string& out) {
  const std::size_t k = dict.find(std::string("'") + key + "'");
  if (k == std::string::npos) return false;
  std::size_t c = dict.find(':', k);
  if (c == std::string::npos) return false;
  ++c;
  while (c < dict.size() && dict[c] == ' ') ++c;
  std::size_t e = c;
  if (e < dict.size() && dict[e] == '(') {
    e = dict.find(')', e);
    if (e == std::string::npos) return false;
    ++e;
  } else if (e < dict.size() && dict[e] == '\'') {
    e = dict.find('\'', e + 1);
    if (e == std::string::npos) return false;
    ++e;
  } else {
    while (e < dict.size() && dict[e] != ',' && dict[e] != '}') ++e;
  }
  out = dict.substr(c, e - c);
  return true;
}
}  // namespace detail

// A two-dimensional little-endian float32 or float64 .npy array (C order).
inline Status read_npy(const std::string& path, NpyArray& out) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return Status::error(StatusCode::file_error, "cannot open '%s': %s", path.c_str(), std::strerror(errno));
  struct Closer {
    std::FILE* f;
    ~Closer() { std::fclose(f); }
  } closer{f};
  unsigned char head[12];
  if (std::fread(head, 1, 10, f) != 10 || std::memcmp(head, "\x93NUMPY", 6) != 0)
    return Status::error(StatusCode::bad_header, "'%s' is not a .npy file (no \\x93NUMPY magic)", path.c_str());
  std::size_t header_length = head[8] | (static_cast<std::size_t>(head[9]) << 8);
  const int version = head[6];
  if (version >= 2) {
    if (std::fread(head + 10, 1, 2, f) != 2) return Status::error(StatusCode::truncated, "'%s': truncated header", path.c_str());
    header_length |= (static_cast<std::size_t>(head[10]) << 16) | (static_cast<std::size_t>(head[11]) << 24);
  } else if (version != 1) {
    return Status::error(StatusCode::bad_header, "'%s': unsupported .npy version %d", path.c_str(), version);
  }
  if (header_length > (1u << 20)) return Status::error(StatusCode::bad_header, "'%s': implausible .npy header", path.c_str());
  std::string dict(header_length, '\0');
  if (std::fread(dict.data(), 1, header_length, f) != header_length)
    return Status::error(StatusCode::truncated, "'%s': truncated .npy header", path.c_str());
  std::string descr, order, shape;
  if (!detail::dict_value(dict, "descr", descr) || !detail::dict_value(dict, "fortran_order", order) ||
      !detail::dict_value(dict, "shape", shape))
    return Status::error(StatusCode::bad_header, "'%s': .npy header lacks descr, fortran_order or shape", path.c_str());
  int width = 0;
  if (descr == "'<f4'") width = 4;
  else if (descr == "'<f8'") width = 8;
  else
    return Status::error(StatusCode::unsupported_dtype, "'%s': dtype %s; expected float32 or float64 ('<f4', '<f8')",
                         path.c_str(), descr.c_str());
  if (order != "False")
    return Status::error(StatusCode::bad_header, "'%s': Fortran-ordered arrays are not supported", path.c_str());
  unsigned long long rows = 0, cols = 0;
  char tail = 0;
  if (std::sscanf(shape.c_str(), "(%llu, %llu%c", &rows, &cols, &tail) != 3 || tail != ')' || rows == 0 || cols == 0)
    return Status::error(StatusCode::shape_mismatch, "'%s': shape %s; expected a non-empty [count, beams] array",
                         path.c_str(), shape.c_str());
  if (rows * cols > (1ull << 31))
    return Status::error(StatusCode::shape_mismatch, "'%s': %llu x %llu values is too large", path.c_str(), rows, cols);
  const std::size_t n = static_cast<std::size_t>(rows * cols);
  std::vector<unsigned char> raw(n * static_cast<std::size_t>(width));
  if (std::fread(raw.data(), 1, raw.size(), f) != raw.size())
    return Status::error(StatusCode::truncated, "'%s': the file holds fewer values than its shape %s says",
                         path.c_str(), shape.c_str());
  if (std::fgetc(f) != EOF)
    return Status::error(StatusCode::bad_header, "'%s': extra bytes after the %s array", path.c_str(), shape.c_str());
  out.rows = static_cast<std::size_t>(rows);
  out.cols = static_cast<std::size_t>(cols);
  out.values.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (width == 4) {
      float v;
      std::memcpy(&v, raw.data() + 4 * i, 4);
      out.values[i] = v;
    } else {
      std::memcpy(&out.values[i], raw.data() + 8 * i, 8);
    }
  }
  return Status::success();
}

// A range in metres as the network sees it: NaN (no return) and +inf -> 1, else range / max range
// clamped to [0, 1] (beyond the sensor's range is "free to the horizon", negative is "touching").
inline double scale_range(double metres, double max_range) noexcept {
  if (std::isnan(metres) || metres == INFINITY) return 1.0;
  const double v = metres / max_range;
  return v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v);
}

// Preprocessed pairs, scaled: x the laser, y = min(x, ground truth).
template <class T>
struct Dataset {
  int count = 0, beams = 0;
  std::vector<T> x, y;
  const T* scan(int i) const noexcept { return x.data() + static_cast<std::size_t>(i) * beams; }
  const T* truth(int i) const noexcept { return y.data() + static_cast<std::size_t>(i) * beams; }
};

template <class T>
Status load_dataset(const std::string& x_path, const std::string& y_path, double max_range, Dataset<T>& out) {
  NpyArray x, y;
  Status s;
  if (!(s = read_npy(x_path, x))) return s;
  if (!(s = read_npy(y_path, y))) return s;
  if (x.rows != y.rows || x.cols != y.cols)
    return Status::error(StatusCode::shape_mismatch, "'%s' is %zu x %zu but '%s' is %zu x %zu: not a pair",
                         x_path.c_str(), x.rows, x.cols, y_path.c_str(), y.rows, y.cols);
  out.count = static_cast<int>(x.rows);
  out.beams = static_cast<int>(x.cols);
  out.x.resize(x.values.size());
  out.y.resize(y.values.size());
  for (std::size_t i = 0; i < x.values.size(); ++i) {
    const double xs = scale_range(x.values[i], max_range);
    const double ys = scale_range(y.values[i], max_range);
    out.x[i] = static_cast<T>(xs);
    out.y[i] = static_cast<T>(ys < xs ? ys : xs);
  }
  return Status::success();
}

// A label mask beside a pair file: [count, beams] of 1 (the beam has ground truth) and 0 (it has
// none: the depth camera that labelled the recording never saw it). An unlabelled beam's target
// becomes NaN, which the trainer's losses (backprop.hpp) and the evaluation (evaluate.hpp) skip, so
// it teaches nothing and is not scored; its laser reading stays the network's input.
template <class T>
Status apply_label_mask(const std::string& mask_path, Dataset<T>& data) {
  NpyArray m;
  Status s;
  if (!(s = read_npy(mask_path, m))) return s;
  if (static_cast<long long>(m.rows) != data.count || static_cast<long long>(m.cols) != data.beams)
    return Status::error(StatusCode::shape_mismatch, "label mask '%s' is %zu x %zu but the pairs are %d x %d",
                         mask_path.c_str(), m.rows, m.cols, data.count, data.beams);
  for (std::size_t i = 0; i < m.values.size(); ++i) {
    const double v = m.values[i];
    if (v != 0.0 && v != 1.0)
      return Status::error(StatusCode::shape_mismatch, "label mask '%s': value %g at scan %zu, beam %zu; expected 0 or 1",
                           mask_path.c_str(), v, i / m.cols, i % m.cols);
  }
  for (std::size_t i = 0; i < m.values.size(); ++i)
    if (m.values[i] == 0.0) data.y[i] = std::numeric_limits<T>::quiet_NaN();
  return Status::success();
}

// Beams with ground truth (all of them unless a label mask was applied).
template <class T>
std::size_t labelled_beams(const Dataset<T>& data) noexcept {
  std::size_t n = 0;
  for (const T v : data.y) n += !std::isnan(v);
  return n;
}

}  // namespace hallucinate::train

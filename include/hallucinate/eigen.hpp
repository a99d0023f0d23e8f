// Fixed-size Eigen vectors as scans: Network::infer/hallucinate accept them like std::array.
#pragma once

#include <Eigen/Core>

#include "scan_traits.hpp"

namespace hallucinate {

template <class T, int rows, int cols, int options, int max_rows, int max_cols>
struct scan_traits<Eigen::Matrix<T, rows, cols, options, max_rows, max_cols>> {
  static_assert(rows == 1 || cols == 1, "hallucinate: a scan is a fixed-size Eigen vector, not a matrix");
  static_assert(rows != Eigen::Dynamic && cols != Eigen::Dynamic,
                "hallucinate: scans are fixed-size; map a dynamic buffer with the pointer overload instead");
  static constexpr bool is_scan = true;
  using scalar = T;
  static constexpr int beams = rows * cols;
};
template <class T, int rows, int cols, int options, int max_rows, int max_cols>
struct scan_traits<Eigen::Array<T, rows, cols, options, max_rows, max_cols>>
    : scan_traits<Eigen::Matrix<T, rows, cols, options, max_rows, max_cols>> {};

}  // namespace hallucinate

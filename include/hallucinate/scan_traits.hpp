// Which fixed-size containers hold a scan of beams: std::array here, Eigen types in eigen.hpp.
#pragma once

#include <array>
#include <cstddef>

namespace hallucinate {

template <class C>
struct scan_traits {
  static constexpr bool is_scan = false;
};
template <class T, std::size_t n>
struct scan_traits<std::array<T, n>> {
  static constexpr bool is_scan = true;
  using scalar = T;
  static constexpr int beams = static_cast<int>(n);
};

namespace spec_check {
template <int scan_beams, int network_beams>
struct scan_length_must_equal_network_beams {
  static_assert(scan_beams == network_beams,
                "hallucinate: the scan's length differs from the network's N; template arguments are "
                "<scan beams, network N>");
  static constexpr bool ok = true;
};
}  // namespace spec_check

}  // namespace hallucinate

// c ? a : b without a branch, for the code whose time must not depend on the data (the heads, the
// scan front end). A compiler may turn a ternary on scalars into a jump (GCC did, around the heads'
// clamps, the cdf's two sides and the bisection, the sanitiser's and the fusion's cases and the far
// risk level's choice), which makes the instruction count depend on the data. The callgrind tests
// (tests/timing) catch each. The bits of a or b, unchanged.
#pragma once

#include <cstdint>
#include <cstring>
#include <type_traits>

namespace hallucinate::detail {

template <class T>
inline T select(bool c, T a, T b) noexcept {
  using U = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
  static_assert(std::is_floating_point<T>::value && sizeof(T) == sizeof(U), "hallucinate: select needs float or double");
  U ua, ub;
  std::memcpy(&ua, &a, sizeof a);
  std::memcpy(&ub, &b, sizeof b);
  const U mask = U(0) - static_cast<U>(c);
  const U r = (ua & mask) | (ub & ~mask);
  T out;
  std::memcpy(&out, &r, sizeof out);
  return out;
}

}  // namespace hallucinate::detail

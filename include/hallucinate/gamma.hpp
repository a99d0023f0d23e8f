// The head's exponent y'^gamma for a compile-time rational gamma: integer and half-integer powers
// are multiplications (and one sqrt), so no std::pow call where it is not needed.
#pragma once

#include <cmath>
#include <ratio>

namespace hallucinate {

template <long long n, class T>
constexpr T integer_power(T x) noexcept {
  static_assert(n >= 0, "integer_power: negative exponent");
  if constexpr (n == 0) {
    return T(1);
  } else if constexpr (n == 1) {
    return x;
  } else {
    const T half = integer_power<n / 2>(x);
    if constexpr (n % 2 == 0) {
      return half * half;
    } else {
      return half * half * x;
    }
  }
}

// x in [0, 1] (the clamped head value), Gamma a std::ratio.
template <class Gamma, class T>
inline T gamma_power(T x) noexcept {
  using g = std::ratio<Gamma::num, Gamma::den>;
  if constexpr (g::den == 1) {
    return integer_power<g::num>(x);
  } else if constexpr (g::den == 2) {
    return integer_power<g::num>(std::sqrt(x));
  } else {
    return std::pow(x, static_cast<T>(g::num) / static_cast<T>(g::den));
  }
}

}  // namespace hallucinate

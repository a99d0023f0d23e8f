// The head's exponent y'^gamma for a compile-time rational gamma: integer and half-integer powers
// are multiplications (and one sqrt), so no std::pow call where it is not needed.
#pragma once

#include <cmath>
#include <ratio>
#include <type_traits>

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

namespace detail {
// f applied to each lane of a vector-extension value, or to a scalar.
template <class V, class F>
inline V each_lane(V x, F&& f) noexcept {
  if constexpr (std::is_arithmetic<V>::value) {
    return f(x);
  } else {
    V r = x;
    for (int i = 0; i < static_cast<int>(sizeof(V) / sizeof(x[0])); ++i) r[i] = f(x[i]);
    return r;
  }
}
}  // namespace detail

// x^gamma for x in [0, 1] (the clamped head value), Gamma a std::ratio; x a scalar or a vector of
// them (layers/simd.hpp).
template <class Gamma, class V>
inline V gamma_power(V x) noexcept {
  using g = std::ratio<Gamma::num, Gamma::den>;
  if constexpr (g::den == 1) {
    return integer_power<g::num>(x);
  } else if constexpr (g::den == 2) {
    return integer_power<g::num>(detail::each_lane(x, [](auto a) { return std::sqrt(a); }));
  } else {
    return detail::each_lane(x, [](auto a) { return std::pow(a, static_cast<decltype(a)>(g::num) / static_cast<decltype(a)>(g::den)); });
  }
}

// d(x^gamma) / dx, for x in (0, 1]: the head's slope, for the trainer's backward pass.
template <class Gamma, class T>
inline T gamma_slope(T x) noexcept {
  using g = std::ratio<Gamma::num, Gamma::den>;
  if constexpr (g::num == 1 && g::den == 1) {
    return T(1);
  } else if constexpr (g::den == 1) {
    return T(g::num) * integer_power<g::num - 1>(x);
  } else if constexpr (g::num == 1 && g::den == 2) {
    return T(0.5) / std::sqrt(x);
  } else {
    return T(g::num) / T(g::den) * std::pow(x, T(g::num) / T(g::den) - T(1));
  }
}

}  // namespace hallucinate

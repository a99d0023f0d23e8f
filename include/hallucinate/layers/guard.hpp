// The input guard and the output head, branch-free so that infer runs the same instructions for any
// input: NaN -> 1 (no return), > 1 -> 1, negative / -inf / denormal -> 0 on the way in; ReLU,
// clamp(max = 1) and ^gamma on the way out. Vector chunks overlap at the end instead of a scalar
// tail loop (recomputing a beam from its source is harmless), so no data ever takes a branch.
#pragma once

#include <cmath>
#include <limits>
#include <type_traits>

#include "../gamma.hpp"
#include "simd.hpp"

namespace hallucinate {

namespace detail {
template <class V, class T>
HALLUCINATE_INLINE V sanitise(V v) noexcept {
  constexpr T smallest_normal = std::numeric_limits<T>::min();
  v = v == v ? v : T(1);               // NaN: no return
  v = v < T(1) ? v : T(1);             // +inf and beyond max range
  return v >= smallest_normal ? v : T(0);  // negative, -inf, denormal
}
template <class Gamma, class V, class T>
HALLUCINATE_INLINE V head(V v) noexcept {
  using g = std::ratio<Gamma::num, Gamma::den>;
  v = v > T(0) ? v : T(0);  // ReLU; NaN -> 0
  v = v < T(1) ? v : T(1);  // clamp(max = 1)
  return gamma_power<g>(v);
}

// Applies f(in chunk) -> out chunk over n values in whole vectors, the last one overlapping.
template <class T, class F>
HALLUCINATE_INLINE void for_each_chunk(const T* in, T* out, int n, F&& f) noexcept {
#if HALLUCINATE_SIMD
  constexpr int W = simd::lanes<T>;
  if (n >= W) {
    for (int c = 0;; c += W) {
      const int at = c + W <= n ? c : n - W;
      simd::store(out + at, f(simd::load(in + at)));
      if (at == n - W) return;
    }
  }
#endif
  for (int i = 0; i < n; ++i) {  // scalars (no SIMD, or fewer beams than lanes)
    T one[1] = {f(in[i])};
    out[i] = one[0];
  }
}
}  // namespace detail

// out[i] = guard(in[i] * scale) for N beams.
template <class T, int N>
inline void guard_input(const T* in, T scale, T* out) noexcept {
  detail::for_each_chunk(in, out, N, [scale](auto v) { return detail::sanitise<decltype(v), T>(v * scale); });
}

// out[i] = scale * head(raw[i]) for N beams.
template <class Gamma, class T, int N>
inline void apply_head(const T* raw, T scale, T* out) noexcept {
  detail::for_each_chunk(raw, out, N, [scale](auto v) { return detail::head<Gamma, decltype(v), T>(v) * scale; });
}

}  // namespace hallucinate

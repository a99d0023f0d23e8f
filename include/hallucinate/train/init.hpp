// Starting a distributional model (head.hpp) from a point model's weights, so a shipped point model
// can be fine-tuned into one: every layer is copied; in the last layer each location channel gets
// the point channel's weights, bias, BatchNorm and running statistics (location_k = clamp(v, 0, 1)^gamma
// is the point head's formula, so each starts as the point model's output), the scale channels get
// zero weights and a BatchNorm shift that makes the scale start at start_scale(k), and the logit
// channels zero weights and shift (equal weights).
#pragma once

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "../head.hpp"
#include "../spec.hpp"
#include "parameters.hpp"

namespace hallucinate::train {

namespace detail {
template <class S>
struct point_spec_of;
template <int B, class Ch, class E, class D, class O, int K, int St, Skip Sk, class G, class Sc, Boundary Bd, int TB,
          class W>
struct point_spec_of<Spec<B, Ch, E, D, O, K, St, Sk, G, Sc, Bd, TB, W>> {
  using type = Spec<B, Ch, E, D, O, K, St, Sk, typename head_of_t<G>::gamma, Sc, Bd, TB, W>;
};
}  // namespace detail
// S's encoder and decoder with the point head of S's gamma: the model a distributional S starts from.
template <class S>
using point_spec_t = typename detail::point_spec_of<S>::type;

// Component k's starting scale (scaled units; 0.01 is 0.3 m at 30 m). The components differ: copies
// of one location channel with equal scales and weights would get equal gradients and stay equal.
inline double start_scale(int k) noexcept { return 0.01 * (1 + 4 * k); }

template <class S>
void init_from_point(const Parameters<point_spec_t<S>>& point, Parameters<S>& p) {
  using P = point_spec_t<S>;
  using T = typename S::scalar;
  using H = typename S::head;
  static_assert(is_distribution_head<H>, "init_from_point: S has a distributional head");
  constexpr int L = S::layers, K = H::components;
  using G = Geometry<S, L - 1>;
  using GP = Geometry<P, L - 1>;
  static_assert(GP::out == 1 && G::out == H::channels && G::in == GP::in && G::kernel == GP::kernel, "");
  // Layers before the last have the same shapes, hence the same place in both flat arrays.
  const std::size_t head_start = Layout<S>::entry(L - 1).weight, stats_start = Layout<S>::channels_offset(L - 1);
  static_assert(Layout<S>::entry(L - 1).weight == Layout<P>::entry(L - 1).weight, "");
  p = Parameters<S>();
  std::copy(point.values.begin(), point.values.begin() + static_cast<std::ptrdiff_t>(head_start), p.values.begin());
  std::copy(point.running_mean.begin(), point.running_mean.begin() + static_cast<std::ptrdiff_t>(stats_start), p.running_mean.begin());
  std::copy(point.running_var.begin(), point.running_var.begin() + static_cast<std::ptrdiff_t>(stats_start), p.running_var.begin());
  p.batches_tracked = point.batches_tracked;
  constexpr int l = L - 1;
  for (int o = 0; o < G::out; ++o) {
    const bool location = o < K;
    for (int i = 0; i < G::in; ++i)
      for (int k = 0; k < G::kernel; ++k)
        p.weight(l)[G::trainer_index(o, i, k)] = location ? point.weight(l)[GP::trainer_index(0, i, k)] : T(0);
    p.bias(l)[o] = location ? point.bias(l)[0] : T(0);
    p.bn_weight(l)[o] = location ? point.bn_weight(l)[0] : T(1);
    double shift = 0.0;  // logits: equal weights
    if (location) shift = point.bn_bias(l)[0];
    else if (o < 2 * K) shift = std::log(std::expm1(start_scale(o - K) - min_scale));  // softplus^-1
    p.bn_bias(l)[o] = static_cast<T>(shift);
    p.mean(l)[o] = location ? point.mean(l)[0] : T(0);
    p.var(l)[o] = location ? point.var(l)[0] : T(1);
  }
}

}  // namespace hallucinate::train

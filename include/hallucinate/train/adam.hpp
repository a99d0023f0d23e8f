// Adam exactly as torch.optim.Adam (1.13, weight_decay 0, amsgrad off) updates one tensor:
//   m = b1 m + (1 - b1) g;  v = b2 v + (1 - b2) g^2
//   p -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

namespace hallucinate::train {

template <class T>
struct Adam {
  double lr = 1e-3, beta1 = 0.9, beta2 = 0.999, eps = 1e-8;
  long long steps = 0;  // t, counted before the update as PyTorch does
  std::vector<T> m, v;  // exp_avg, exp_avg_sq

  void resize(std::size_t n) {
    m.assign(n, T(0));
    v.assign(n, T(0));
  }
  // Call once per optimiser step before update(); update() may then run on disjoint slices in parallel.
  void begin_step() noexcept { ++steps; }
  void update(T* params, const T* grad, std::size_t begin, std::size_t end) noexcept {
    const double bc1 = 1.0 - std::pow(beta1, static_cast<double>(steps));
    const double bc2 = 1.0 - std::pow(beta2, static_cast<double>(steps));
    const T step_size = static_cast<T>(lr / bc1);
    const T bc2_sqrt = static_cast<T>(std::sqrt(bc2));
    const T b1 = static_cast<T>(beta1), b2 = static_cast<T>(beta2);
    const T one_b1 = static_cast<T>(1.0 - beta1), one_b2 = static_cast<T>(1.0 - beta2);
    const T e = static_cast<T>(eps);
    // Separate arrays, never aliased: said so, so that the loop vectorises.
    T* __restrict pp = params;
    const T* __restrict gp = grad;
    T* __restrict mp = m.data();
    T* __restrict vp = v.data();
    for (std::size_t i = begin; i < end; ++i) {
      const T g = gp[i];
      const T mi = mp[i] * b1 + g * one_b1;
      const T vi = vp[i] * b2 + one_b2 * g * g;
      mp[i] = mi;
      vp[i] = vi;
      pp[i] -= step_size * (mi / (std::sqrt(vi) / bc2_sqrt + e));
    }
  }
};

}  // namespace hallucinate::train

// The training losses, per beam, on the scaled true range y in [0, 1], with their derivatives with
// respect to the last layer's output h (after its BatchNorm, head.hpp's raw channel values v):
//
//   rmsle    point head: sqrt(mean((ln(yhat + 1) - ln(y + 1))^2)) over the batch (the paper's; computed
//            in backprop.hpp, whose code for it predates this file and stays bit for bit)
//   pinball  point head, level q: mean of q (y - yhat) where y >= yhat, (1 - q) (yhat - y) below; its
//            minimiser is the q-quantile of the truth, so yhat is a range the truth is nearer than with
//            probability q (the baseline for a distributional head's r_q)
//   nll      distributional heads: mean negative log-likelihood of y under the mixture on the whole line,
//            -log sum_k w_k exp(-|y - mu_k| / b_k) / (2 b_k)   (one Laplace: log(2b) + |y - mu| / b)
//   truncated_nll  the same under the belief head.hpp deploys, the mixture conditioned on [0, 1]: the
//            nll plus log Z, Z = sum_k w_k m_k, m_k = 1 - exp(-mu_k / b_k) / 2 - exp(-(1 - mu_k) / b_k) / 2
//            the component's mass in [0, 1] (mu_k lies in [0, 1]). The nll charges for mass outside
//            [0, 1] (it lowers the density inside); the deployed belief renormalises it away, so its
//            quantiles are not the ones the nll fitted. This one fits those.
//
// Channel formulas are head.hpp's: mu_k = clamp(v_k, 0, 1)^gamma, b_k = min_scale + softplus(v_{K+k}),
// w = softmax(v_{2K..3K-1}). Derivatives follow PyTorch's conventions for the formulas as written in
// python/make_head_train_goldens.py: the location passes the gradient where 0 < v <= 1 (the point
// head's ReLU and clamp), |d|' = sign(d) with sign(0) = 0, the pinball's kink belongs to y >= yhat.
#pragma once

#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

#include "../gamma.hpp"
#include "../head.hpp"

namespace hallucinate::train {

enum class LossKind { automatic, rmsle, nll, pinball, truncated_nll };

struct Loss {
  LossKind kind = LossKind::automatic;  // rmsle for the point head, nll for a distributional one
  double quantile = 0.5;               // the pinball loss's level q, in (0, 1)
};

inline const char* loss_name(LossKind k) noexcept {
  return k == LossKind::rmsle           ? "rmsle"
         : k == LossKind::nll           ? "nll"
         : k == LossKind::truncated_nll ? "truncated_nll"
         : k == LossKind::pinball       ? "pinball"
                                        : "automatic";
}

// The losses a caller may name, in the order messages list them; loss_kind_of reads loss_name back.
inline constexpr LossKind named_losses[] = {LossKind::rmsle, LossKind::nll, LossKind::truncated_nll, LossKind::pinball};
inline bool loss_kind_of(std::string_view name, LossKind& out) noexcept {
  for (const LossKind k : named_losses)
    if (name == loss_name(k)) {
      out = k;
      return true;
    }
  return false;
}
// "rmsle, nll, truncated_nll or pinball": for messages.
inline std::string named_losses_text() {
  std::string t;
  constexpr std::size_t n = sizeof named_losses / sizeof named_losses[0];
  for (std::size_t i = 0; i < n; ++i) t += (i == 0 ? "" : i + 1 == n ? " or " : ", ") + std::string(loss_name(named_losses[i]));
  return t;
}

// The likelihood losses, which need a belief.
inline bool is_likelihood(LossKind k) noexcept { return k == LossKind::nll || k == LossKind::truncated_nll; }

// The loss a head trains with: `automatic` resolved, and a loss the head cannot use refused.
template <class H>
Loss resolve_loss(Loss loss) {
  constexpr bool distribution = is_distribution_head<H>;
  if (loss.kind == LossKind::automatic) loss.kind = distribution ? LossKind::nll : LossKind::rmsle;
  if (distribution && !is_likelihood(loss.kind))
    throw std::invalid_argument(std::string("hallucinate::train: a ") + head_name(H::kind) +
                                " head trains by nll or truncated_nll, not " + loss_name(loss.kind));
  if (!distribution && is_likelihood(loss.kind))
    throw std::invalid_argument(std::string("hallucinate::train: ") + loss_name(loss.kind) +
                                " needs a distributional head (the point head has no belief)");
  if (loss.kind == LossKind::pinball && !(loss.quantile > 0.0 && loss.quantile < 1.0))
    throw std::invalid_argument("hallucinate::train: the pinball level must lie in (0, 1)");
  return loss;
}

namespace detail {
template <class T>
inline T sigmoid(T s) noexcept {  // softplus' slope, without overflow on either side
  if (s >= T(0)) return T(1) / (T(1) + std::exp(-s));
  const T e = std::exp(s);
  return e / (T(1) + e);
}
template <class T>
inline T sign(T d) noexcept {
  return d > T(0) ? T(1) : d < T(0) ? T(-1) : T(0);
}
}  // namespace detail

// The pinball loss of one beam at level q, and its derivative with respect to yhat.
template <class T>
inline T pinball(T y, T yhat, T q, T* dyhat) noexcept {
  const T d = y - yhat;
  if (d >= T(0)) {
    if (dyhat) *dyhat = -q;
    return q * d;
  }
  if (dyhat) *dyhat = T(1) - q;
  return (q - T(1)) * d;
}

// One beam's NLL from its raw channels h[0 .. 3K) (H::channels of them); with dh, writes
// d NLL / d h[c] times `unit` (the mean's 1 / (batch * beams)) for every channel. `truncated`: the
// belief conditioned on [0, 1] (LossKind::truncated_nll).
template <class H, class T>
inline T beam_nll(const T* h, T y, T unit, T* dh, bool truncated = false) noexcept {
  static_assert(is_distribution_head<H>, "beam_nll: a distributional head");
  constexpr int K = H::components;
  T mu[K], b[K], logw[K], a[K], c[K];
  for (int k = 0; k < K; ++k) {
    const T v = h[k];
    c[k] = v > T(0) ? v : T(0);
    c[k] = c[k] < T(1) ? c[k] : T(1);
    mu[k] = gamma_power<typename H::gamma>(c[k]);
    b[k] = T(min_scale) + softplus(h[K + k]);
  }
  if constexpr (K > 1) {  // log softmax of the logits
    T m = h[2 * K];
    for (int k = 1; k < K; ++k) m = h[2 * K + k] > m ? h[2 * K + k] : m;
    T s = T(0);
    for (int k = 0; k < K; ++k) s += std::exp(h[2 * K + k] - m);
    const T lse = m + std::log(s);
    for (int k = 0; k < K; ++k) logw[k] = h[2 * K + k] - lse;
  } else {
    logw[0] = T(0);
  }
  T top = T(0);
  for (int k = 0; k < K; ++k) {
    a[k] = logw[k] - std::log(T(2) * b[k]) - std::fabs(y - mu[k]) / b[k];
    top = k == 0 || a[k] > top ? a[k] : top;
  }
  T total = T(0);
  for (int k = 0; k < K; ++k) total += std::exp(a[k] - top);
  T loss = -(top + std::log(total));
  // The conditioning: each component's mass in [0, 1] and its derivatives (expm1 keeps a wide
  // component's small mass exact).
  T mass[K], below[K], above[K], z = T(0);
  if (truncated) {
    for (int k = 0; k < K; ++k) {
      below[k] = std::exp(-mu[k] / b[k]);         // 2 x the mass below 0
      above[k] = std::exp(-(T(1) - mu[k]) / b[k]);  // 2 x the mass above 1
      mass[k] = T(-0.5) * (std::expm1(-mu[k] / b[k]) + std::expm1(-(T(1) - mu[k]) / b[k]));
      z += std::exp(logw[k]) * mass[k];
    }
    loss += std::log(z);
  }
  if (dh) {
    for (int k = 0; k < K; ++k) {
      const T r = K > 1 ? std::exp(a[k] - top) / total : T(1);  // the component's responsibility
      const T d = y - mu[k];
      const T passes = h[k] > T(0) && !(h[k] > T(1)) ? T(1) : T(0);
      T dmu = -r * detail::sign(d) / b[k];
      T db = r * (T(1) / b[k] - std::fabs(d) / (b[k] * b[k]));
      T dlogit = std::exp(logw[k]) - r;
      if (truncated) {  // d log Z: the component's share of Z times its mass's derivatives
        const T share = std::exp(logw[k]) / z;
        dmu += share * T(0.5) * (below[k] - above[k]) / b[k];
        db -= share * T(0.5) * (above[k] * (T(1) - mu[k]) + below[k] * mu[k]) / (b[k] * b[k]);
        dlogit += std::exp(logw[k]) * (mass[k] / z - T(1));
      }
      dh[k] = passes != T(0) ? unit * dmu * gamma_slope<typename H::gamma>(h[k]) : T(0);
      dh[K + k] = unit * db * detail::sigmoid(h[K + k]);
      if constexpr (K > 1) dh[2 * K + k] = unit * dlogit;
    }
  }
  return loss;
}

// The NLL of y under a decoded belief (head.hpp's Belief, beam i): the evaluator's figure; `truncated`:
// under the mixture conditioned on [0, upper], as LossKind::truncated_nll.
template <class T, int K, int N>
inline double belief_nll(const Belief<T, K, N>& bel, int i, double y, bool truncated = false) noexcept {
  double a[K], top = 0.0, z = 0.0;
  const double upper = bel.upper;
  for (int k = 0; k < K; ++k) {
    const double b = bel.scale[k][i], w = bel.weight[k][i];
    const double mu = bel.location[k][i];
    a[k] = std::log(w) - std::log(2.0 * b) - std::fabs(y - mu) / b;
    top = k == 0 || a[k] > top ? a[k] : top;
    if (truncated) z += w * -0.5 * (std::expm1(-mu / b) + std::expm1(-(upper - mu) / b));
  }
  double total = 0.0;
  for (int k = 0; k < K; ++k) total += std::exp(a[k] - top);
  return -(top + std::log(total)) + (truncated ? std::log(z) : 0.0);
}

}  // namespace hallucinate::train

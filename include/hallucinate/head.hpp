// The output head: what the last layer's channels say about each beam, chosen in the spec at compile
// time. Spec's Gamma argument is either a std::ratio (the paper's point head with that gamma) or one
// of the heads below.
//
//   PointHead<Gamma>            1 channel:  y = clamp(v, 0, 1)^gamma, the paper's head
//   LaplaceHead<Gamma>          2 channels: a Laplace belief over the true range (location, scale)
//   LaplaceMixtureHead<K,Gamma> 3K channels: K Laplace hypotheses per beam with weights (K >= 2), e.g.
//                               a near one (a table top the laser passes under) and a far one (the
//                               wall the laser sees), instead of one value between them
//
// Channel order of the last layer (PyTorch's output [batch, C, N]): the K locations, then the K
// scales, then (mixtures only) the K weight logits. From the raw channel values v:
//   location_k = clamp(v_k, 0, 1)^gamma          (the point head's formula, so a point model's last
//                                                 layer starts a distributional one)
//   scale_k    = min_scale + softplus(v_{K+k})   softplus(s) = max(s, 0) + log1p(exp(-|s|))
//   weight_k   = softmax(v_{2K..3K-1})_k         (1 for a single Laplace)
// Every belief is over the scaled true range (range / max_range); in metres both location and scale
// are multiplied by max_range. The belief is this mixture conditioned on [0, upper], where every true
// range lies (see truncated_cdf). python/hallucinate_ref/heads.py is the PyTorch reference of the same.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <ratio>
#include <type_traits>

#include "gamma.hpp"
#include "select.hpp"

namespace hallucinate {

enum class HeadKind { point, laplace, laplace_mixture };

template <class Gamma = std::ratio<2>>
struct PointHead {
  static constexpr HeadKind kind = HeadKind::point;
  static constexpr int components = 1;
  static constexpr int channels = 1;
  using gamma = std::ratio<Gamma::num, Gamma::den>;
};

template <class Gamma = std::ratio<2>>
struct LaplaceHead {
  static constexpr HeadKind kind = HeadKind::laplace;
  static constexpr int components = 1;
  static constexpr int channels = 2;
  using gamma = std::ratio<Gamma::num, Gamma::den>;
};

template <int K, class Gamma = std::ratio<2>>
struct LaplaceMixtureHead {
  static_assert(K >= 2, "hallucinate: a mixture head needs K >= 2 components (K = 1 is LaplaceHead)");
  static constexpr HeadKind kind = HeadKind::laplace_mixture;
  static constexpr int components = K;
  static constexpr int channels = 3 * K;
  using gamma = std::ratio<Gamma::num, Gamma::den>;
};

// The names a weights file's metadata uses ("head", and "components" for a mixture).
constexpr const char* head_name(HeadKind k) noexcept {
  return k == HeadKind::point ? "point" : k == HeadKind::laplace ? "laplace" : "laplace_mixture";
}

namespace detail {
template <class T>
struct is_ratio : std::false_type {};
template <std::intmax_t N, std::intmax_t D>
struct is_ratio<std::ratio<N, D>> : std::true_type {};
template <class H, class = void>
struct head_of {
  static_assert(is_ratio<H>::value, "hallucinate spec: the head argument must be a std::ratio (gamma) or a head");
  using type = PointHead<H>;
};
template <class H>
struct head_of<H, std::void_t<decltype(H::kind)>> {
  using type = H;
};
}  // namespace detail
// The head a spec's Gamma argument names.
template <class H>
using head_of_t = typename detail::head_of<H>::type;

template <class H>
inline constexpr bool is_distribution_head = H::kind != HeadKind::point;

// The smallest scale a belief may have (scaled units; 7.3 mm at 30 m): keeps the likelihood finite
// where the laser is exactly right. A power of two, so it is the same number in float and double.
inline constexpr double min_scale = 1.0 / 4096.0;

// Data-independent time: libm's exp leaves its fast path for arguments of large magnitude (|x| >= 88
// in float, >= 512 in double) and log1p takes a different path for each range of its argument, so
// the instruction count would depend on the beam. Every exp here has a non-positive argument, held
// above exp_floor (whose exp is still a normal number); log1p of [0, 1] is a fixed series.
namespace detail {
// select (select.hpp): c ? a : b without a branch.
template <class T>
inline constexpr T exp_floor = std::is_same<T, float>::value ? T(-87) : T(-500);
// exp(x) for x <= 0; below exp_floor (float: exp < 1.7e-38) it gives exp(exp_floor).
template <class T>
inline T exp_nonpositive(T x) noexcept {
  return std::exp(select(x > exp_floor<T>, x, exp_floor<T>));  // NaN -> the floor
}
// 1/(2k+1) + t2 (1/(2k+3) + t2 (... 1/(2 Terms + 1))), the coefficients folded at compile time.
template <int k, int Terms>
inline double atanh_tail(double t2) noexcept {
  if constexpr (k == Terms) {
    return 1.0 / (2 * Terms + 1);
  } else {
    return 1.0 / (2 * k + 1) + t2 * atanh_tail<k + 1, Terms>(t2);
  }
}
// log1p(e) for e in [0, 1]: 2 atanh(t), t = e / (2 + e) <= 1/3, by its series 2t + 2t t^2 (1/3 + t^2/5
// + ...) in a fixed number of terms (truncated below 1e-9 relative for float, 2e-18 for double). Float
// runs it in double: within 0.52 ulp of log1p (double: 2 ulp).
template <int Terms>
inline double log1p_series(double e) noexcept {
  const double t = e / (2.0 + e), t2 = t * t;
  const double two_t = 2.0 * t;
  return two_t + two_t * (t2 * atanh_tail<1, Terms>(t2));
}
template <class T>
inline T log1p_unit(T e) noexcept {
  static_assert(std::is_same<T, float>::value || std::is_same<T, double>::value, "hallucinate: float or double");
  return std::is_same<T, float>::value ? static_cast<T>(log1p_series<7>(static_cast<double>(e)))
                                       : static_cast<T>(log1p_series<17>(static_cast<double>(e)));
}
}  // namespace detail

template <class T>
inline T softplus(T s) noexcept {
  return detail::select(s > T(0), s, T(0)) + detail::log1p_unit(detail::exp_nonpositive(-std::fabs(s)));
}

// Per-beam belief over the true range, K components, N beams, in the units of the call that made
// it (scaled, or metres). `upper` is what no true range exceeds there: 1 scaled, max_range in metres.
template <class T, int K, int N>
struct Belief {
  static constexpr int components = K;
  static constexpr int beams = N;
  using Beam = std::array<T, static_cast<std::size_t>(N)>;
  std::array<Beam, static_cast<std::size_t>(K)> location{}, scale{}, weight{};
  T upper = T(1);
};

// raw: the last layer's output, position-major (beam i's C channels at raw[i * C]).
template <class H, class T, int N>
inline void decode_belief(const T* raw, T unit, Belief<T, H::components, N>& b) noexcept {
  static_assert(is_distribution_head<H>, "hallucinate: decode_belief needs a distributional head");
  constexpr std::size_t K = H::components, C = H::channels;
  b.upper = unit;
  for (std::size_t i = 0; i < std::size_t(N); ++i) {
    const T* v = raw + i * C;
    T logits_max = T(0);
    if constexpr (K > 1) {
      logits_max = v[2 * K];
      for (std::size_t k = 1; k < K; ++k) logits_max = detail::select(v[2 * K + k] > logits_max, v[2 * K + k], logits_max);
    }
    T total = T(0);
    for (std::size_t k = 0; k < K; ++k) {
      T c = detail::select(v[k] > T(0), v[k], T(0));  // NaN -> 0, as the point head
      c = detail::select(c < T(1), c, T(1));
      b.location[k][i] = gamma_power<typename H::gamma>(c) * unit;
      b.scale[k][i] = (T(min_scale) + softplus(v[K + k])) * unit;
      const T e = K > 1 ? detail::exp_nonpositive(v[2 * K + k] - logits_max) : T(1);
      b.weight[k][i] = e;
      total += e;
    }
    for (std::size_t k = 0; k < K; ++k) b.weight[k][i] /= total;
  }
}

namespace detail {
// One Laplace component's P(true range < r): 0.5 exp(z) below the location, 1 - 0.5 exp(-z) above,
// from the one exp(-|z|) both need, so neither side is a branch.
template <class T>
inline T laplace_cdf(T r, T mu, T b) noexcept {
  const T z = (r - mu) / b;
  const T half_tail = T(0.5) * exp_nonpositive(-std::fabs(z));
  return select(z < T(0), half_tail, T(1) - half_tail);
}
template <class T>
inline T clamp_to(T v, T lo, T hi) noexcept {
  v = select(v > lo, v, lo);  // NaN -> lo
  return select(v < hi, v, hi);
}
}  // namespace detail

// The bisection steps of a mixture's quantile: one per mantissa bit, the same for every input.
template <class T>
inline constexpr int quantile_steps = std::numeric_limits<T>::digits;

namespace detail {
// The mixture's own P(true range < r), before the conditioning below.
template <class T, int K, int N>
inline T cumulative_at(const Belief<T, K, N>& b, std::size_t i, T r) noexcept {
  T p = T(0);
  for (std::size_t k = 0; k < std::size_t(K); ++k)
    p += b.weight[k][i] * laplace_cdf(r, b.location[k][i], b.scale[k][i]);
  return p;
}
// A true range lies in [0, upper] (the simulator and the front end never give another), so the belief
// is the mixture conditioned on it: P(true range < r) = (F(r) - F(0)) / (F(upper) - F(0)), F the
// mixture's CDF. Without it a wide component's tail below 0 m is mass "nearer than 0", and r_a of a
// beam the network is unsure of falls to 0 m: an obstacle inside the robot where the laser saw a wall
// metres away (the contact phantoms at the edges of no-return runs, docs/navigation.md). Where the
// mixture has less than min_mass in [0, upper] it says nothing about the beam, and the belief is
// uniform there; above it a float's rounding of F (2^-24) is at most 2^-12 of the conditioned
// probability. A power of two, the same number in float and double.
template <class T>
inline constexpr T min_mass = T(1.0 / 4096.0);
template <class T>
struct Support {
  T below_zero;  // F(0)
  T mass;        // F(upper) - F(0)
  bool informative() const noexcept { return mass >= min_mass<T>; }
};
template <class T, int K, int N>
inline Support<T> support_at(const Belief<T, K, N>& b, std::size_t i) noexcept {
  const T f0 = cumulative_at(b, i, T(0));
  return {f0, cumulative_at(b, i, b.upper) - f0};
}
template <class T, int K, int N>
inline T truncated_cdf(const Belief<T, K, N>& b, std::size_t i, T r) noexcept {
  const Support<T> s = support_at(b, i);
  const T rc = clamp_to(r, T(0), b.upper);  // NaN -> 0
  const T conditioned = (cumulative_at(b, i, rc) - s.below_zero) / select(s.informative(), s.mass, T(1));
  return clamp_to(select(s.informative(), conditioned, rc / b.upper), T(0), T(1));
}
}  // namespace detail

// P(true range < r) on beam i, the belief conditioned on [0, upper].
template <class T, int K, int N>
inline T cumulative(const Belief<T, K, N>& b, int i, T r) noexcept {
  return detail::truncated_cdf(b, static_cast<std::size_t>(i), r);
}

// The range r_a per beam with P(true range < r_a) = a, in [0, upper]: a = 0.5 is the median, a = 0.05
// a conservative range (the truth is nearer only 5 % of the time). a is clamped into [1e-6, 1 - 1e-6];
// callers validate it where it is configured. The mixture's CDF reaches F(0) + a (F(upper) - F(0))
// there; bisection on [0, upper] takes quantile_steps steps for every beam and every head.
template <class T, int K, int N>
inline void quantile(const Belief<T, K, N>& b, T a, T* out) noexcept {
  a = detail::clamp_to(a, T(1e-6), T(1) - T(1e-6));
  // Beams in blocks, each bisection step over a whole block: the beams' steps are independent, so the
  // processor overlaps them instead of waiting on one beam's chain of steps. Each beam's operations
  // are the same as one beam alone.
  constexpr std::size_t block = 16;
  for (std::size_t first = 0; first < std::size_t(N); first += block) {
    const std::size_t n = std::size_t(N) - first < block ? std::size_t(N) - first : block;
    T lo[block], hi[block], target[block];
    bool informative[block];
    for (std::size_t j = 0; j < n; ++j) {
      const detail::Support<T> s = detail::support_at(b, first + j);
      informative[j] = s.informative();
      target[j] = s.below_zero + a * s.mass;
      lo[j] = T(0);
      hi[j] = b.upper;
    }
    for (int step = 0; step < quantile_steps<T>; ++step) {
      for (std::size_t j = 0; j < n; ++j) {
        const T mid = T(0.5) * (lo[j] + hi[j]);
        const bool below = detail::cumulative_at(b, first + j, mid) < target[j];
        lo[j] = detail::select(below, mid, lo[j]);
        hi[j] = detail::select(below, hi[j], mid);
      }
    }
    for (std::size_t j = 0; j < n; ++j)
      out[first + j] = detail::clamp_to(detail::select(informative[j], T(0.5) * (lo[j] + hi[j]), a * b.upper), T(0), b.upper);
  }
}

// P(an obstacle lies nearer than d on beam i) = P(true range < d), for d in the belief's units.
template <class T, int K, int N>
inline void probability_within(const Belief<T, K, N>& b, T d, T* out) noexcept {
  for (std::size_t i = 0; i < std::size_t(N); ++i) out[i] = detail::truncated_cdf(b, i, d);
}

// The belief's standard deviation per beam (a Laplace's is sqrt(2) scale; a mixture's includes how
// far apart its hypotheses are): the "spread" a planner can keep away from. It is the mixture's own,
// before the conditioning on [0, upper]: a beam the network knows nothing of keeps a large spread.
// The variance is a sum of non-negative terms around the mean: E[r^2] - mean^2 would cancel to rounding noise when the scale
// is small beside the location (a float's 1e-8 in 0.25 is 4e-5 of spread at the smallest scale).
template <class T, int K, int N>
inline void spread(const Belief<T, K, N>& b, T* out) noexcept {
  for (std::size_t i = 0; i < std::size_t(N); ++i) {
    T mean = T(0);
    for (std::size_t k = 0; k < std::size_t(K); ++k) mean += b.weight[k][i] * b.location[k][i];
    T var = T(0);
    for (std::size_t k = 0; k < std::size_t(K); ++k) {
      const T s = b.scale[k][i], d = b.location[k][i] - mean;
      var += b.weight[k][i] * (T(2) * s * s + d * d);
    }
    out[i] = std::sqrt(var);
  }
}

}  // namespace hallucinate

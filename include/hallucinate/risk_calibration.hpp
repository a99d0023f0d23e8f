// RiskCalibration: the map from the risk level a a caller asks for to the level of the network's own
// belief that gives it. A distributional model is calibrated when the truth is nearer than its r_a
// for a fraction a of the beams; a trained one is off by a few points. A weights file may carry the
// correction fitted on its validation scenes (metadata risk_calibration, io/metadata.hpp;
// tools/train/fit_risk_calibration.py writes it): knots (asked level, belief level), both rising. The
// map runs through (0, 0), the knots and (1, 1), linear in between, so it is monotone and sends
// [0, 1] onto [0, 1]; without knots it is the identity. Asking for a then fuses the belief's r at
// belief_level(a), and the belief's P(obstacle within d) = m reads as asked_level(m) (the inverse
// map), the probability the same validation scenes bear out.
//
// Checked once when it is made (from_knots, or constant() in a constant expression); after that both
// directions are a fixed loop over every segment with no branch on the value, so their time does not
// depend on the data, and their output is in [0, 1] for any input (NaN gives 0).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include "head.hpp"
#include "status.hpp"

namespace hallucinate {

template <class T>
class RiskCalibration {
 public:
  static constexpr int capacity = 32;  // knots a file may give
  using Knots = std::array<double, capacity>;

  // Why a set of knots is refused (first_bad_knot).
  enum class Fault { none, count, outside, falls, too_close };
  struct Check {
    Fault fault = Fault::none;
    int knot = -1;
  };

  // The identity: the asked level is the belief's.
  constexpr RiskCalibration() noexcept = default;

  // The first knot that cannot be used, and why: 1 to capacity knots, each level in (0, 1), both
  // strictly rising; and, rounded to float (the coarser scalar, so that the knots serve a network
  // of either type), still rising from 0 to 1 with every segment's slope a finite float.
  static constexpr Check first_bad_knot(int n, const Knots& asked, const Knots& belief) noexcept {
    if (n < 1 || n > capacity) return {Fault::count, n};
    for (int j = 0; j < n; ++j) {
      const double a = asked[at(j)], m = belief[at(j)];
      if (!(a > 0.0 && a < 1.0) || !(m > 0.0 && m < 1.0)) return {Fault::outside, j};
      if (j > 0 && !(a > asked[at(j - 1)] && m > belief[at(j - 1)])) return {Fault::falls, j};
    }
    for (int j = 0; j <= n; ++j) {
      const double a0 = j > 0 ? rounded(asked[at(j - 1)]) : 0.0, m0 = j > 0 ? rounded(belief[at(j - 1)]) : 0.0;
      const double a1 = j < n ? rounded(asked[at(j)]) : 1.0, m1 = j < n ? rounded(belief[at(j)]) : 1.0;
      if (!(a1 > a0 && m1 > m0) || !(finite_float((m1 - m0) / (a1 - a0)) && finite_float((a1 - a0) / (m1 - m0))))
        return {Fault::too_close, j < n ? j : n - 1};
    }
    return {};
  }

  // From n knots (asked[j], belief[j]); on an error `out` is left as it was.
  static Status from_knots(const double* asked, const double* belief, int n, RiskCalibration& out) noexcept {
    // The count first: `asked` and `belief` hold n values, which may be fewer than capacity.
    if (n < 1 || n > capacity)
      return Status::error(StatusCode::bad_metadata, "risk_calibration: %d knots; 1 to %d expected", n, capacity);
    if (asked == nullptr || belief == nullptr) return Status::error(StatusCode::bad_argument, "risk_calibration: no knots given");
    Knots a{}, m{};
    for (int j = 0; j < n; ++j) {
      a[at(j)] = asked[j];
      m[at(j)] = belief[j];
    }
    const Check c = first_bad_knot(n, a, m);
    const int j = c.knot;
    switch (c.fault) {
      case Fault::none:
        break;
      case Fault::count:
        return Status::error(StatusCode::bad_metadata, "risk_calibration: %d knots; 1 to %d expected", n, capacity);
      case Fault::outside:
        return Status::error(StatusCode::bad_metadata, "risk_calibration knot %d (%g:%g): both levels must be in (0, 1)", j,
                             a[at(j)], m[at(j)]);
      case Fault::falls:
        return Status::error(StatusCode::bad_metadata,
                             "risk_calibration knot %d (%g:%g) does not rise above knot %d (%g:%g) in both levels", j,
                             a[at(j)], m[at(j)], j - 1, a[at(j - 1)], m[at(j - 1)]);
      case Fault::too_close:
        return Status::error(StatusCode::bad_metadata,
                             "risk_calibration knot %d (%g:%g): too close to its neighbours (or to 0 or 1) for a float "
                             "to keep the levels rising",
                             j, a[at(j)], m[at(j)]);
    }
    out = constant(n, a, m);
    return Status::success();
  }

  // The same as a constant expression (hallucinate-embed writes one into a compiled-in network):
  // knots first_bad_knot refuses do not compile there, and give the identity at run time.
  static constexpr RiskCalibration constant(int n, const Knots& asked, const Knots& belief) noexcept {
    if (first_bad_knot(n, asked, belief).fault != Fault::none) return refused();
    RiskCalibration c;
    c.knots_ = n;
    for (int j = 0; j <= n; ++j) {
      const double a0 = j > 0 ? asked[at(j - 1)] : 0.0, m0 = j > 0 ? belief[at(j - 1)] : 0.0;
      const double a1 = j < n ? asked[at(j)] : 1.0, m1 = j < n ? belief[at(j)] : 1.0;
      c.asked_[at(j)] = static_cast<T>(a0);
      c.belief_[at(j)] = static_cast<T>(m0);
      // Slopes from the rounded ends, so that each segment meets the next knot as the scalar holds it.
      c.up_[at(j)] = static_cast<T>((double(static_cast<T>(m1)) - double(static_cast<T>(m0))) /
                                    (double(static_cast<T>(a1)) - double(static_cast<T>(a0))));
      c.down_[at(j)] = static_cast<T>((double(static_cast<T>(a1)) - double(static_cast<T>(a0))) /
                                      (double(static_cast<T>(m1)) - double(static_cast<T>(m0))));
    }
    c.asked_[at(n + 1)] = T(1);
    c.belief_[at(n + 1)] = T(1);
    return c;
  }

  // The same knots in another scalar type; knots that were accepted for one are accepted for both.
  template <class U>
  RiskCalibration<U> as() const noexcept {
    typename RiskCalibration<U>::Knots a{}, m{};
    for (int j = 0; j < knots_; ++j) {
      a[at(j)] = asked_knot(j);
      m[at(j)] = belief_knot(j);
    }
    return knots_ > 0 ? RiskCalibration<U>::constant(knots_, a, m) : RiskCalibration<U>{};
  }

  bool identity() const noexcept { return knots_ == 0; }
  int knots() const noexcept { return knots_; }
  // Knot j (0 .. knots() - 1) as this scalar type holds it.
  double asked_knot(int j) const noexcept { return double(asked_[at(j + 1)]); }
  double belief_knot(int j) const noexcept { return double(belief_[at(j + 1)]); }

  // The belief's level whose r gives the asked level a.
  T belief_level(T a) const noexcept { return through(asked_, belief_, up_, a); }
  // The asked level a belief probability m stands for: the inverse of belief_level.
  T asked_level(T m) const noexcept { return through(belief_, asked_, down_, m); }
  // asked_level on n values in place (P(obstacle within d) per beam).
  void asked_levels(T* m, std::size_t n) const noexcept {
    for (std::size_t i = 0; i < n; ++i) m[i] = asked_level(m[i]);
  }

 private:
  static constexpr std::size_t at(int j) noexcept { return static_cast<std::size_t>(j); }
  static constexpr double rounded(double v) noexcept { return double(static_cast<float>(v)); }
  static constexpr bool finite_float(double v) noexcept {
    return v == v && v <= double(std::numeric_limits<float>::max()) && v >= -double(std::numeric_limits<float>::max());
  }
  // Not constexpr: calling it in a constant expression stops the compilation.
  static RiskCalibration refused() noexcept { return RiskCalibration{}; }

  // Segment j runs from (from[j], to[j]) to (from[j + 1], to[j + 1]) with the given slope; every
  // segment is evaluated and the last one starting at or below v is kept, held between its ends.
  T through(const std::array<T, capacity + 2>& from, const std::array<T, capacity + 2>& to,
            const std::array<T, capacity + 1>& slope, T v) const noexcept {
    v = detail::clamp_to(v, T(0), T(1));  // NaN -> 0
    if (knots_ == 0) return v;            // a property of the weights, not of the data
    T out = v;
    for (int j = 0; j <= knots_; ++j) {
      const std::size_t i = at(j);
      const T on = detail::clamp_to(to[i] + (v - from[i]) * slope[i], to[i], to[i + 1]);
      out = detail::select(v >= from[i], on, out);
    }
    return out;
  }

  int knots_ = 0;
  // The segments' ends: (0, 0), the knots, (1, 1); and each segment's slope both ways.
  std::array<T, capacity + 2> asked_{}, belief_{};
  std::array<T, capacity + 1> up_{}, down_{};
};

}  // namespace hallucinate

// RiskCalibration: the map from the risk level a a caller asks for to the level of the network's own
// belief that gives it. A distributional model is calibrated when the truth is nearer than its r_a
// for a fraction a of the beams; a trained one is off by a few points (its r_0.05 is nearer than the
// truth for 7.5 % of the test beams, say). A weights file may carry the correction fitted on its
// validation scenes (metadata risk_calibration, io/metadata.hpp; tools/train/fit_risk_calibration.py
// writes it): knots (asked a, model level m), both rising. The map runs through (0, 0), the knots and
// (1, 1), linear in between, so it is monotone and sends (0, 1) into (0, 1); without knots it is the
// identity. Asking for a then fuses the model's r_m, and the model's P(obstacle within d) = m reads as
// the asked level a (the inverse map), the probability the same validation scenes bear out.
//
// Checked once when it is made (from_knots); after that both directions are a fixed loop over every
// segment with no branch on the value, so their time does not depend on the data.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

#include "head.hpp"
#include "status.hpp"

namespace hallucinate {

template <class T>
class RiskCalibration {
 public:
  static constexpr int capacity = 32;  // knots a file may give

  // The identity: the asked level is the model's.
  constexpr RiskCalibration() noexcept = default;

  // From n knots (asked[j], model[j]); each in (0, 1), finite, strictly rising in both. On an error
  // `out` is left as it was.
  static Status from_knots(const double* asked, const double* model, int n, RiskCalibration& out) noexcept {
    if (n < 1 || n > capacity)
      return Status::error(StatusCode::bad_metadata, "risk_calibration: %d knots; 1 to %d expected", n, capacity);
    if (asked == nullptr || model == nullptr) return Status::error(StatusCode::bad_argument, "risk_calibration: no knots given");
    for (int j = 0; j < n; ++j) {
      if (!(asked[j] > 0.0 && asked[j] < 1.0) || !(model[j] > 0.0 && model[j] < 1.0))
        return Status::error(StatusCode::bad_metadata, "risk_calibration knot %d (%g:%g): both levels must be in (0, 1)", j,
                             asked[j], model[j]);
      if (j > 0 && !(asked[j] > asked[j - 1] && model[j] > model[j - 1]))
        return Status::error(StatusCode::bad_metadata,
                             "risk_calibration knot %d (%g:%g) does not rise above knot %d (%g:%g) in both levels", j,
                             asked[j], model[j], j - 1, asked[j - 1], model[j - 1]);
      // The knots must still rise in this scalar type, so that every segment has a finite slope.
      const T ta = static_cast<T>(asked[j]), tm = static_cast<T>(model[j]);
      const T below_a = j > 0 ? static_cast<T>(asked[j - 1]) : T(0), below_m = j > 0 ? static_cast<T>(model[j - 1]) : T(0);
      if (!(ta > below_a && tm > below_m && ta < T(1) && tm < T(1)))
        return Status::error(StatusCode::bad_metadata, "risk_calibration knot %d (%g:%g) is too close to the one before", j,
                             asked[j], model[j]);
    }
    std::array<double, capacity> a{}, m{};
    for (int j = 0; j < n; ++j) {
      a[at(j)] = asked[j];
      m[at(j)] = model[j];
    }
    out = constant(n, a, m);
    return Status::success();
  }

  // The same without the checks, as a constant expression: for knots from_knots has accepted
  // (hallucinate-embed writes one into a compiled-in network).
  static constexpr RiskCalibration constant(int n, const std::array<double, capacity>& asked,
                                            const std::array<double, capacity>& model) noexcept {
    RiskCalibration c;
    c.knots_ = n;
    c.asked_ = asked;
    c.model_ = model;
    c.forward_ = Segments::through(asked, model, n);
    c.inverse_ = Segments::through(model, asked, n);
    return c;
  }

  // The same knots in another scalar type (the loader reads them as double).
  template <class U>
  RiskCalibration<U> as() const noexcept {
    RiskCalibration<U> c;
    if (knots_ > 0) RiskCalibration<U>::from_knots(asked_.data(), model_.data(), knots_, c);  // checked when made
    return c;
  }

  bool identity() const noexcept { return knots_ == 0; }
  int knots() const noexcept { return knots_; }
  double asked_knot(int j) const noexcept { return asked_[at(j)]; }
  double model_knot(int j) const noexcept { return model_[at(j)]; }

  // The model level whose r gives the asked level a (a clamped into [0, 1]).
  T model_level(T a) const noexcept { return forward_.of(a, knots_); }
  // The asked level a model probability m stands for: the inverse of model_level.
  T asked_level(T m) const noexcept { return inverse_.of(m, knots_); }
  // asked_level on n values in place (P(obstacle within d) per beam).
  void asked_levels(T* m, std::size_t n) const noexcept {
    for (std::size_t i = 0; i < n; ++i) m[i] = asked_level(m[i]);
  }

 private:
  static constexpr std::size_t at(int j) noexcept { return static_cast<std::size_t>(j); }

  // Segment j starts at x[j] with value y[j] and rises by slope[j]; segment 0 starts at (0, 0) and
  // segment n, the last, ends at (1, 1).
  struct Segments {
    std::array<T, capacity + 1> x{}, y{}, slope{};
    static constexpr Segments through(const std::array<double, capacity>& from, const std::array<double, capacity>& to,
                                      int n) noexcept {
      Segments s;
      double x0 = 0.0, y0 = 0.0;
      for (int j = 0; j <= n; ++j) {
        const double x1 = j < n ? from[at(j)] : 1.0, y1 = j < n ? to[at(j)] : 1.0;
        s.x[at(j)] = static_cast<T>(x0);
        s.y[at(j)] = static_cast<T>(y0);
        s.slope[at(j)] = static_cast<T>((y1 - y0) / (x1 - x0));
        x0 = x1;
        y0 = y1;
      }
      return s;
    }
    // Every segment is evaluated; the last one starting at or below v is kept. No knots: v itself.
    T of(T v, int n) const noexcept {
      if (n == 0) return v;  // a property of the weights, not of the data
      v = detail::clamp_to(v, T(0), T(1));
      T out = v;
      for (int j = 0; j <= n; ++j) {
        const std::size_t i = at(j);
        out = detail::select(v >= x[i], y[i] + (v - x[i]) * slope[i], out);
      }
      return detail::clamp_to(out, T(0), T(1));
    }
  };

  int knots_ = 0;
  std::array<double, capacity> asked_{}, model_{};
  Segments forward_{}, inverse_{};
};

}  // namespace hallucinate

// RiskCalibration (risk_calibration.hpp): the map from an asked risk level to the belief's own runs
// through (0, 0), the knots and (1, 1), linear in between; its inverse undoes it; bad knots are one
// line and change nothing. Expected values are worked out here from the knots, not read back.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <utility>

#include <hallucinate/risk_calibration.hpp>

using namespace hallucinate;

namespace {
constexpr double asked[] = {0.01, 0.05, 0.1, 0.5};
constexpr double model[] = {0.0036, 0.0323, 0.0727, 0.4836};

// The piecewise-linear interpolation through (0, 0), the knots and (1, 1), written out directly.
double through(const double* from, const double* to, int n, double v) {
  double x0 = 0, y0 = 0;
  for (int j = 0; j <= n; ++j) {
    const double x1 = j < n ? from[j] : 1.0, y1 = j < n ? to[j] : 1.0;
    if (v <= x1) return y0 + (v - x0) / (x1 - x0) * (y1 - y0);
    x0 = x1;
    y0 = y1;
  }
  return 1.0;
}

template <class T>
RiskCalibration<T> fitted() {
  RiskCalibration<T> c;
  const Status s = RiskCalibration<T>::from_knots(asked, model, 4, c);
  REQUIRE_MESSAGE(s.ok(), s.message());
  return c;
}
}  // namespace

TEST_CASE_TEMPLATE("without knots both directions are the identity on [0, 1], and clamp the rest", T, float, double) {
  const RiskCalibration<T> c;
  CHECK(c.identity());
  for (const T a : {T(0), T(0.001), T(0.05), T(0.5), T(0.999), T(1)}) {
    CHECK(c.belief_level(a) == a);
    CHECK(c.asked_level(a) == a);
  }
  const T inf = std::numeric_limits<T>::infinity(), nan = std::numeric_limits<T>::quiet_NaN();
  for (const auto& [v, want] : {std::pair<T, T>{T(-3), T(0)}, {T(7), T(1)}, {-inf, T(0)}, {inf, T(1)}, {nan, T(0)}}) {
    CHECK(c.belief_level(v) == want);
    CHECK(c.asked_level(v) == want);
  }
}

TEST_CASE_TEMPLATE("the map interpolates the knots, through (0, 0) and (1, 1), and its inverse undoes it", T, float, double) {
  const RiskCalibration<T> c = fitted<T>();
  CHECK_FALSE(c.identity());
  const double tolerance = std::is_same<T, float>::value ? 2e-7 : 1e-15;
  for (int j = 0; j < 4; ++j) {
    CHECK(double(c.belief_level(T(asked[j]))) == doctest::Approx(model[j]).epsilon(tolerance * 10));
    CHECK(double(c.asked_level(T(model[j]))) == doctest::Approx(asked[j]).epsilon(tolerance * 10));
  }
  T last_forward = T(-1), last_inverse = T(-1);
  for (int i = 0; i <= 1000; ++i) {
    const double v = i / 1000.0;
    CAPTURE(v);
    const T f = c.belief_level(T(v)), g = c.asked_level(T(v));
    CHECK(double(f) == doctest::Approx(through(asked, model, 4, v)).epsilon(1e-5).scale(1e-6));
    CHECK(double(g) == doctest::Approx(through(model, asked, 4, v)).epsilon(1e-5).scale(1e-6));
    CHECK(double(c.asked_level(f)) == doctest::Approx(v).epsilon(1e-5).scale(1e-6));
    CHECK(f >= last_forward);  // monotone
    CHECK(g >= last_inverse);
    CHECK(f >= T(0));
    CHECK(f <= T(1));
    last_forward = f;
    last_inverse = g;
  }
  CHECK(c.belief_level(T(0)) == T(0));
  CHECK(c.belief_level(T(1)) == T(1));
  // Outside [0, 1], infinities and NaN are clamped, both ways, never outside it.
  const T inf = std::numeric_limits<T>::infinity(), nan = std::numeric_limits<T>::quiet_NaN();
  for (const auto& [v, want] : {std::pair<T, T>{T(-3), T(0)}, {T(7), T(1)}, {-inf, T(0)}, {inf, T(1)}, {nan, T(0)}}) {
    CHECK(c.belief_level(v) == want);
    CHECK(c.asked_level(v) == want);
  }
}

TEST_CASE("knots a float can barely tell apart still give a map that never falls, or are refused") {
  // A steep segment between close knots: its slope is taken from the ends as the scalar holds them,
  // and each segment's value is held between its ends.
  int accepted = 0;
  for (int k = 1; k <= 60; ++k) {
    const double a[] = {0.3, 0.3 + k * 1.3e-8}, m[] = {0.1, 0.9};
    RiskCalibration<float> c;
    if (!RiskCalibration<float>::from_knots(a, m, 2, c).ok()) continue;
    ++accepted;
    float last_f = -1.0f, last_g = -1.0f;
    for (float v = 0.29999f; v < 0.30001f; v = std::nextafter(v, 1.0f)) {
      CHECK(c.belief_level(v) >= last_f);
      last_f = c.belief_level(v);
    }
    for (float v = 0.89999f; v < 0.90001f; v = std::nextafter(v, 1.0f)) {
      CHECK(c.asked_level(v) >= last_g);
      last_g = c.asked_level(v);
    }
  }
  CHECK(accepted > 30);
}

TEST_CASE("the constant a compiled-in network carries is the map, and as<>() keeps its knots") {
  std::array<double, RiskCalibration<float>::capacity> a{}, m{};
  for (int j = 0; j < 4; ++j) {
    a[std::size_t(j)] = asked[j];
    m[std::size_t(j)] = model[j];
  }
  static constexpr std::array<double, RiskCalibration<float>::capacity> ca{0.1, 0.5}, cm{0.07, 0.48};
  static constexpr RiskCalibration<float> compiled = RiskCalibration<float>::constant(2, ca, cm);
  CHECK(compiled.knots() == 2);
  CHECK(compiled.belief_level(0.5f) == doctest::Approx(0.48f));
  const RiskCalibration<float> made = RiskCalibration<float>::constant(4, a, m);
  for (int i = 0; i <= 100; ++i)
    CHECK(double(made.belief_level(i / 100.0f)) == doctest::Approx(through(asked, model, 4, i / 100.0)).epsilon(1e-5).scale(1e-6));
  // The same knots in double through as<>(), as the float held them.
  const RiskCalibration<double> wide = made.as<double>();
  REQUIRE(wide.knots() == 4);
  for (int j = 0; j < 4; ++j) CHECK(wide.belief_knot(j) == double(static_cast<float>(model[j])));
  // Knots the checks refuse give the identity at run time (and do not compile in a constant expression).
  std::array<double, RiskCalibration<float>::capacity> falling{0.5, 0.4}, rising{0.1, 0.2};
  CHECK(RiskCalibration<float>::constant(2, falling, rising).identity());
}

TEST_CASE("bad knots are one line naming the knot, and leave the calibration as it was") {
  RiskCalibration<float> c = fitted<float>();
  auto refused = [&](const double* a, const double* m, int n, std::initializer_list<const char*> words) {
    const Status s = RiskCalibration<float>::from_knots(a, m, n, c);
    CHECK_FALSE(s.ok());
    const std::string msg = s.message();
    CHECK(msg.find('\n') == std::string::npos);
    for (const char* w : words) CHECK_MESSAGE(msg.find(w) != std::string::npos, msg << " lacks " << w);
    CHECK(c.knots() == 4);
    CHECK(c.belief_knot(3) == double(static_cast<float>(model[3])));
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  refused(asked, model, 0, {"0 knots", "1 to 32"});
  refused(asked, model, 33, {"33 knots"});
  const double falls[] = {0.1, 0.05}, flat[] = {0.1, 0.1}, rising[] = {0.1, 0.2};
  refused(falls, rising, 2, {"knot 1", "does not rise"});
  refused(rising, flat, 2, {"knot 1", "does not rise"});
  const double zero[] = {0.0}, one[] = {1.0}, half[] = {0.5}, bad[] = {nan};
  refused(zero, half, 1, {"knot 0", "(0, 1)"});
  refused(half, one, 1, {"knot 0", "(0, 1)"});
  refused(bad, half, 1, {"knot 0"});
  refused(nullptr, half, 1, {"no knots"});
  // Levels a float cannot tell apart.
  const double close_a[] = {0.5, 0.5 + 1e-12}, close_m[] = {0.4, 0.6};
  refused(close_a, close_m, 2, {"knot 1", "too close"});
  const double tiny[] = {1e-60}, near_one[] = {1.0 - 1e-12};
  refused(tiny, half, 1, {"knot 0", "too close"});
  refused(half, near_one, 1, {"knot 0", "too close"});
  // A slope no float can hold: a first knot just above 0.
  const double denormal[] = {1e-40};
  refused(denormal, half, 1, {"knot 0", "too close"});
  // The same knots are refused for a double network too: a loaded calibration serves either type.
  auto wide = std::make_unique<RiskCalibration<double>>();
  CHECK_FALSE(RiskCalibration<double>::from_knots(close_a, close_m, 2, *wide).ok());
}

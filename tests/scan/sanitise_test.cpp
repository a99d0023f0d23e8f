// Sanitising against REP 117 and the authors' training convention, beam by beam.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>

#include <hallucinate/scan/sanitise.hpp>

using namespace hallucinate::scan;

namespace {
constexpr float inf = std::numeric_limits<float>::infinity();
constexpr float not_a_number = std::numeric_limits<float>::quiet_NaN();

struct Case {
  float reading;
  BeamState state;
  float scaled;  // network input for s = 30 m
};

void check(const Sanitising& s, const Case& c) {
  float scaled = -1.0f;
  const BeamState st = sanitise_beam(c.reading, s, 0.05, 29.5, 1.0f / 30.0f, scaled);
  INFO("reading " << c.reading);
  CHECK(st == c.state);
  CHECK(scaled == doctest::Approx(c.scaled).epsilon(1e-6));
}
}  // namespace

TEST_CASE("REP 117 preset: range_min 0.05 m, range_max 29.5 m, s 30 m") {
  const Sanitising s = Sanitising::rep117();
  const Case cases[] = {
      {not_a_number, BeamState::invalid, 1.0f},       // NaN: invalid, told "no return"
      {inf, BeamState::too_far, 1.0f},       // +inf: no return within range
      {-inf, BeamState::too_close, 0.0f},    // -inf: too close to measure
      {29.5f, BeamState::too_far, 1.0f},     // at range_max: the driver's no-return encoding
      {40.0f, BeamState::too_far, 1.0f},     // beyond range_max
      {0.04f, BeamState::too_close, 0.0f},   // below range_min
      {-1.0f, BeamState::too_close, 0.0f},   // negative
      {0.05f, BeamState::valid, 0.05f / 30}, // exactly range_min is valid
      {15.0f, BeamState::valid, 0.5f},
      {29.4f, BeamState::valid, 29.4f / 30},
  };
  for (const Case& c : cases) check(s, c);
}

TEST_CASE("NaN as too close, -inf as no return: both are configurable") {
  Sanitising s;
  s.nan = Reading::too_close;
  s.below_range_min = Reading::no_return;
  check(s, {not_a_number, BeamState::invalid, 0.0f});
  check(s, {-inf, BeamState::too_close, 1.0f});
  check(s, {0.01f, BeamState::too_close, 1.0f});
}

TEST_CASE("authors' training preset: only NaN and +inf are replaced by s; finite values pass") {
  const Sanitising s = Sanitising::authors_training();
  check(s, {not_a_number, BeamState::invalid, 1.0f});
  check(s, {inf, BeamState::too_far, 1.0f});
  check(s, {-inf, BeamState::too_close, 0.0f});
  // range limits are not applied: what the S300 logs held went in as it was, clamped to [0, s]
  check(s, {29.7f, BeamState::valid, 29.7f / 30});
  check(s, {0.01f, BeamState::valid, 0.01f / 30});
  check(s, {45.0f, BeamState::valid, 1.0f});
  check(s, {-2.0f, BeamState::valid, 0.0f});
}

TEST_CASE("named sentinels mean no return, within the tolerance and no further") {
  Sanitising s;
  s.no_return_at(81.91f).no_return_at(50.0f);
  REQUIRE(s.check().ok());
  float scaled = 0;
  CHECK(sanitise_beam(81.91f, s, 0.0, 100.0, 1.0f / 30, scaled) == BeamState::sentinel);
  CHECK(scaled == 1.0f);
  CHECK(sanitise_beam(50.0004f, s, 0.0, 100.0, 1.0f / 30, scaled) == BeamState::sentinel);
  CHECK(sanitise_beam(49.99f, s, 0.0, 100.0, 1.0f / 30, scaled) == BeamState::valid);
  CHECK(sanitise_beam(81.8f, s, 0.0, 100.0, 1.0f / 30, scaled) == BeamState::valid);
  // without naming them they are ordinary readings
  CHECK(sanitise_beam(50.0f, Sanitising{}, 0.0, 100.0, 1.0f / 30, scaled) == BeamState::valid);
}

TEST_CASE("bad sanitising settings are one-line errors") {
  Sanitising s;
  for (int i = 0; i < Sanitising::max_sentinels + 1; ++i) s.no_return_at(float(i) + 10.0f);
  CHECK(s.check().code() == hallucinate::StatusCode::bad_argument);
  CHECK(std::string(s.check().message()).find("at most 8") != std::string::npos);
  Sanitising t;
  t.no_return_at(inf);
  CHECK(!t.check().ok());
  Sanitising u;
  u.sentinel_tolerance = not_a_number;
  CHECK(!u.check().ok());
}

TEST_CASE("a whole scan: counts add up, and no NaN or out-of-range value reaches the network input") {
  const float readings[] = {not_a_number, inf, -inf, 0.0f, 1.0f, 29.5f, 81.91f, 3e38f, -3e38f, not_a_number, 2.0f, 1e-30f};
  ScanGeometry g;
  g.count = static_cast<int>(sizeof readings / sizeof readings[0]);
  g.range_min = 0.02f;
  g.range_max = 29.5f;
  Sanitising s;
  s.no_return_at(81.91f);
  float scaled[12];
  BeamState states[12];
  const SanitiseCounts c = sanitise(readings, g, s, 30.0f, scaled, states);
  CHECK(c.total() == g.count);
  CHECK(c.invalid == 2);
  CHECK(c.sentinel == 1);
  CHECK(c.valid == 2);                   // 1.0 and 2.0
  CHECK(c.too_far == 3);                 // +inf, 29.5, 3e38
  CHECK(c.too_close == 4);               // -inf, 0.0, -3e38, 1e-30
  for (int k = 0; k < g.count; ++k) {
    CHECK(std::isfinite(scaled[k]));
    CHECK(scaled[k] >= 0.0f);
    CHECK(scaled[k] <= 1.0f);
  }
}

// docs/scan.md's sanitising rules written out one by one, in their order: the oracle for the
// library's branch-free loop, which evaluates every rule on every beam and selects.
template <class R, class T>
BeamState rules_one_by_one(R r, const Sanitising& s, double range_min, double range_max, T inv_max_range,
                           T& scaled) {
  const T far = T(1), near = T(0);
  const double d = static_cast<double>(r);
  if (d != d) {
    scaled = s.nan == Reading::no_return ? far : near;
    return BeamState::invalid;
  }
  if (s.is_sentinel(d)) {
    scaled = far;
    return BeamState::sentinel;
  }
  if ((std::isinf(d) && d < 0.0) || (s.range_limits && d < range_min)) {
    scaled = s.below_range_min == Reading::too_close ? near : far;
    return BeamState::too_close;
  }
  if ((std::isinf(d) && d > 0.0) || (s.range_limits && d >= range_max)) {
    scaled = far;
    return BeamState::too_far;
  }
  const T v = static_cast<T>(d) * inv_max_range;
  scaled = v < near ? near : (v > far ? far : v);
  return BeamState::valid;
}

// sanitise() must agree with the rules one by one on every kind of reading, in every setting, for
// both the vectorised body of the loop and its remainder; so must sanitise_beam.
template <class R>
void check_scan_equals_beams(const Sanitising& s, bool limits_from_geometry) {
  const R special[] = {R(NAN), R(INFINITY), -R(INFINITY), R(0), R(-0.0), R(1), R(29.5), R(29.4999), R(0.05), R(0.0499),
                       R(81.91), R(81.9104), R(81.9106), R(50), R(3e38), R(-3e38), R(1e-30), R(-1e-30), R(1e-45),
                       R(30), R(31), R(-1)};
  constexpr int n = 203;  // not a multiple of any vector width
  R readings[n];
  for (int k = 0; k < n; ++k)
    readings[k] = k % 3 == 0 ? special[std::size_t(k / 3) % (sizeof special / sizeof special[0])] : R(0.37 * k);
  ScanGeometry g;
  g.count = n;
  g.range_min = limits_from_geometry ? 0.05f : 0.0f;
  g.range_max = limits_from_geometry ? 29.5f : 100.0f;
  float scaled[n];
  BeamState states[n];
  const SanitiseCounts c = sanitise(readings, g, s, 30.0f, scaled, states);
  SanitiseCounts expected;
  int differ = 0;
  for (int k = 0; k < n; ++k) {
    float one = -1.0f, beam = -1.0f;
    const BeamState st = rules_one_by_one(readings[k], s, double(g.range_min), double(g.range_max), 1.0f / 30.0f, one);
    const BeamState st_beam = sanitise_beam(readings[k], s, double(g.range_min), double(g.range_max), 1.0f / 30.0f, beam);
    expected.add(st);
    differ += st != states[k] || one != scaled[k] || st != st_beam || one != beam;
  }
  CHECK_MESSAGE(differ == 0, differ << " of " << n << " beams differ");
  CHECK(c.valid == expected.valid);
  CHECK(c.too_far == expected.too_far);
  CHECK(c.too_close == expected.too_close);
  CHECK(c.invalid == expected.invalid);
  CHECK(c.sentinel == expected.sentinel);
}

TEST_CASE("a whole scan at once gives the rules' state and value for every beam, in every setting") {
  Sanitising nan_near = Sanitising::rep117();
  nan_near.nan = Reading::too_close;
  nan_near.below_range_min = Reading::no_return;
  Sanitising sentinels = Sanitising::rep117();
  sentinels.no_return_at(81.91f).no_return_at(50.0f);
  Sanitising authors_sentinel = Sanitising::authors_training();
  authors_sentinel.no_return_at(81.91f);
  for (const Sanitising& s : {Sanitising::rep117(), Sanitising::authors_training(), nan_near, sentinels, authors_sentinel})
    for (bool limits : {true, false}) {
      check_scan_equals_beams<float>(s, limits);
      check_scan_equals_beams<double>(s, limits);
    }
}

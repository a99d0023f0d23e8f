// The laser sees what is at its height; the ground truth (eq. 1) sees everything in [eps, H].
// Expected values come from hand geometry of objects at known poses.
#include <doctest/doctest.h>

#include <cmath>

#include "hallucinate_sim/sim.hpp"

using namespace hallucinate::sim;

namespace {

// Index of the beam closest to robot-frame angle a.
std::size_t beam_at(const LaserSpec& l, double a) {
  return static_cast<std::size_t>(std::lround((a - l.angle_min()) / l.angle_increment));
}

ScanPair noiseless_scan(const Scene& s, Pose2D pose, std::size_t beams = 126) {
  PairSimulator sim(s, LaserSpec::s300(beams).noiseless(), TruthSpec{});
  Rng rng(1);
  return sim.simulate(pose, rng);
}

void back_wall(Scene& s, double x) {
  s.begin_object(Family::wall, "test", {x, 0, 0});
  s.add(Footprint::box({x + 0.1, 0}, 0, 0.1, 20), 0, 2.5);
}

}  // namespace

TEST_CASE("table: the laser hits a leg, the ground truth has the top") {
  Scene s;
  TableSize t;  // 1.2 x 0.8, top 0.71..0.74, legs r = 0.025 inset 0.05
  add_table(s, {3, 0, 0}, t, "test");
  back_wall(s, 6.0);
  const LaserSpec l = LaserSpec::s300();
  // Near-left leg centre at (3 - 0.55, 0.35). Turn the robot so beam 70 points straight at it.
  const Vec2 leg{2.45, 0.35};
  const double bearing = std::atan2(leg.y, leg.x);
  const std::size_t i = 70;
  const Pose2D pose{0, 0, bearing - l.angle(i)};
  const ScanPair p = noiseless_scan(s, pose);
  CHECK(p.x[i] == doctest::Approx(std::hypot(leg.x, leg.y) - 0.025).epsilon(1e-6));
  // The ray to that leg crosses the top's front edge x = 2.4 first (at y = 2.4 tan(bearing) < 0.4).
  REQUIRE(2.4 * std::tan(bearing) < 0.4);
  CHECK(p.y[i] == doctest::Approx(2.4 / std::cos(bearing)).epsilon(1e-6));

  // Straight ahead between the legs: the laser reaches the wall, the truth stops at the top.
  const ScanPair q = noiseless_scan(s, {0, 0, 0});
  for (double a : {0.0, 0.05, -0.05}) {
    const std::size_t k = beam_at(l, a);
    const double th = l.angle(k);
    CAPTURE(th);
    CHECK(q.x[k] == doctest::Approx(6.0 / std::cos(th)).epsilon(1e-6));
    CHECK(q.y[k] == doctest::Approx(2.4 / std::cos(th)).epsilon(1e-6));
  }
}

TEST_CASE("glass: absent from x, present in y; a glass return when forced") {
  Scene s;
  s.begin_object(Family::glass_wall, "test", {2, 0, 0});
  s.add(Footprint::box({2.025, 0}, 0, 0.025, 3), 0, 2.5, Material::glass);  // face at x = 2
  back_wall(s, 5.0);
  const LaserSpec l = LaserSpec::s300().noiseless();
  PairSimulator sim(s, l, TruthSpec{});
  Rng rng(3);
  const ScanPair p = sim.simulate({0, 0, 0}, rng);
  for (std::size_t i = 0; i < l.beams; ++i) {
    const double c = std::cos(l.angle(i));
    CHECK(p.x[i] == doctest::Approx(5.0 / c).epsilon(1e-6));
    CHECK(p.y[i] == doctest::Approx(2.0 / c).epsilon(1e-6));
  }
  LaserSpec always = l;
  always.glass_return_probability = 1.0;
  PairSimulator sim2(s, always, TruthSpec{});
  const ScanPair g = sim2.simulate({0, 0, 0}, rng);
  CHECK(g.x[63] == doctest::Approx(2.0 / std::cos(l.angle(63))).epsilon(1e-6));
}

TEST_CASE("ground truth keeps only parts whose heights meet [eps, H]") {
  Scene s;
  s.begin_object(Family::shelf, "test", {0, 0, 0});
  s.add(Footprint::box({2.1, 0}, 0, 0.1, 2), 1.6, 2.0);   // above H = 1.5: not an obstacle
  s.add(Footprint::box({3.1, 0}, 0, 0.1, 2), 0.0, 0.03);  // below eps = 0.05: a floor plate
  s.add(Footprint::box({4.1, 0}, 0, 0.1, 2), 1.4, 1.6);   // straddles H: an obstacle
  back_wall(s, 6.0);
  const ScanPair p = noiseless_scan(s, {0, 0, 0});
  CHECK(p.y[63] == doctest::Approx(4.0 / std::cos(LaserSpec::s300().angle(63))).epsilon(1e-6));
  CHECK(p.x[63] == doctest::Approx(6.0 / std::cos(LaserSpec::s300().angle(63))).epsilon(1e-6));
}

TEST_CASE("nothing within max_range: x is +inf and y is max_range") {
  Scene s;
  back_wall(s, 40.0);
  const ScanPair p = noiseless_scan(s, {0, 0, 0});
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    CHECK(std::isinf(p.x[i]));
    CHECK(p.x[i] > 0);
    CHECK(p.y[i] == 30.0f);
  }
}

TEST_CASE("sensor model: noise sigma, quantisation, dropouts") {
  Scene s;
  back_wall(s, 4.0);
  LaserSpec l = LaserSpec::s300().noiseless();
  l.noise_sigma_min = l.noise_sigma_max = 0.02;
  PairSimulator sim(s, l, TruthSpec{});
  Rng rng(11);
  double sum = 0, sum2 = 0;
  std::size_t n = 0;
  for (int k = 0; k < 400; ++k) {
    const ScanPair p = sim.simulate({0, 0, 0}, rng);
    for (std::size_t i = 0; i < l.beams; ++i) {
      const double e = p.x[i] - 4.0 / std::cos(l.angle(i));
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  // Five standard errors of the estimators (mean: sigma/sqrt(n), sd: sigma/sqrt(2n)).
  CHECK(std::abs(mean) < 5 * 0.02 / std::sqrt(double(n)));
  CHECK(std::abs(sd / 0.02 - 1) < 5 / std::sqrt(2.0 * n));

  LaserSpec q = LaserSpec::s300();  // 0.01 m units
  q.dropout_probability = 0.1;
  PairSimulator simq(s, q, TruthSpec{});
  std::size_t nan = 0, total = 0;
  for (int k = 0; k < 200; ++k) {
    const ScanPair p = simq.simulate({0, 0, 0}, rng);
    for (float v : p.x) {
      ++total;
      if (std::isnan(v)) {
        ++nan;
        continue;
      }
      CHECK(std::abs(v / 0.01 - std::round(v / 0.01)) < 1e-3);
    }
  }
  const double f = double(nan) / total;
  CHECK(std::abs(f - 0.1) < 5 * std::sqrt(0.1 * 0.9 / total));
  q.dropout_probability = 1.0;
  PairSimulator all(s, q, TruthSpec{});
  for (float v : all.simulate({0, 0, 0}, rng).x) CHECK(std::isnan(v));
}

TEST_CASE("beams are centred on forward for N = 126 and N = 128") {
  for (std::size_t n : {126u, 128u}) {
    const LaserSpec l = LaserSpec::s300(n);
    CHECK(l.angle(0) == doctest::Approx(-l.angle(n - 1)));
    CHECK(l.angle(n - 1) - l.angle(0) == doctest::Approx((n - 1) * deg(0.5)));
  }
  CHECK(LaserSpec::s300(126).angle(0) == doctest::Approx(deg(-31.25)));
}

TEST_CASE("360-degree ring: an obstacle behind the robot is seen across the seam") {
  Scene s;
  s.begin_object(Family::pillar, "test", {-3, 0, 0});
  s.add(Footprint::circle({-3, 0}, 0.3), 0, 2);  // spans about +-5.7 degrees around 180
  const LaserSpec l = LaserSpec::s300(720).noiseless();
  REQUIRE(l.angle(0) == doctest::Approx(deg(-179.75)));
  const ScanPair p = noiseless_scan(s, {0, 0, 0}, 720);
  for (std::size_t i = 0; i < 720; ++i) {
    const double th = l.angle(i);
    const double off = pi - std::abs(th);  // angle away from straight behind
    // Ray-circle by hand: centre 3 m away at off degrees from the ray.
    const double perp = 3 * std::sin(off);
    if (perp < 0.3 - 1e-6 && std::cos(off) > 0) {
      CHECK(p.x[i] == doctest::Approx(3 * std::cos(off) - std::sqrt(0.09 - perp * perp)).epsilon(1e-6));
    } else if (perp > 0.3 + 1e-6) {
      CHECK(std::isinf(p.x[i]));
    }
  }
  CHECK(std::isfinite(p.x[0]));
  CHECK(std::isfinite(p.x[719]));
  CHECK(std::isinf(p.x[360]));
}

TEST_CASE("y <= x on every beam with a range, and y is finite, on the default recipe") {
  const Recipe rec = load_recipe(std::string(HALLUCINATE_SIM_RECIPES) + "/default.recipe");
  std::size_t hidden = 0, beams = 0;
  for (const SplitSpec& split : rec.splits) {
    SplitSpec small = split;
    small.scenes = 12;
    const SplitData d = generate_split(rec, small);
    for (std::size_t k = 0; k < d.x.size(); ++k) {
      const float x = d.x[k], y = d.y[k];
      if (!(std::isfinite(y) && y > 0 && y <= rec.laser.max_range)) FAIL_CHECK("bad y " << y);
      if (std::isfinite(x)) {
        if (!(y <= x)) FAIL_CHECK("y > x: " << y << " > " << x);
        if (!(x >= rec.laser.range_min && x <= rec.laser.max_range)) FAIL_CHECK("x out of range " << x);
        hidden += y < x - 0.1f;
      } else if (!std::isnan(x) && !(std::isinf(x) && x > 0)) {
        FAIL_CHECK("x is -inf");
      }
      ++beams;
    }
  }
  // The data must contain obstacles the laser misses, or there is nothing to learn.
  CHECK(hidden > beams / 100);
}

// Real lasers in the simulator (docs/dataset.md, "Real lasers"): a coarser laser resampled to the
// model grid by the front end's min rule, per-scene mounting heights, mixed pixels at depth edges,
// dropouts at grazing incidence, and a yaw jitter that moves the laser and not the truth. Expected
// values come from hand geometry.
#include <doctest/doctest.h>

#include <cmath>
#include <sstream>

#include "hallucinate_sim/dataset.hpp"
#include "hallucinate_sim/sim.hpp"

using namespace hallucinate::sim;

namespace {

void wall_at(Scene& s, double x) {
  s.begin_object(Family::wall, "test", {x, 0, 0});
  s.add(Footprint::box({x + 0.1, 0}, 0, 0.1, 40), 0, 2.5);
}

ScanPair scan(const Scene& s, const LaserSpec& l, Pose2D pose = {0, 0, 0}, std::uint64_t seed = 1) {
  PairSimulator sim(s, l, TruthSpec{});
  Rng rng(seed);
  return sim.simulate(pose, rng);
}

}  // namespace

TEST_CASE("a 1 degree laser is resampled to the 0.5 degree grid: each grid beam the nearest of the laser beams over it") {
  Scene s;
  wall_at(s, 5.0);
  LaserSpec l = LaserSpec::s300(127).noiseless();  // 63 degrees at 0.5; the laser has 64 beams at 1 degree
  l.laser_increment = deg(1.0);
  const LaserSpec n = l.native();
  CHECK(n.beams == 64);
  CHECK(n.angle_min() == doctest::Approx(l.angle_min()));
  const ScanPair p = scan(s, l);
  // Grid beam 2k sits on laser beam k; grid beam 2k + 1 between laser beams k and k + 1, which both
  // cover it: the nearer of the two, the one closer to straight ahead.
  for (std::size_t j = 0; j < l.beams; ++j) {
    const std::size_t k = j / 2;
    double expected = 5.0 / std::cos(n.angle(k));
    if (j % 2 == 1) expected = std::min(expected, 5.0 / std::cos(n.angle(k + 1)));
    CAPTURE(j);
    CHECK(p.x[j] == doctest::Approx(expected).epsilon(1e-6));
    CHECK(p.y[j] <= p.x[j]);
  }
  // The truth stays on the grid's own beams.
  CHECK(p.y[40] == doctest::Approx(5.0 / std::cos(l.angle(40))).epsilon(1e-6));
}

TEST_CASE("mixed pixels fall between the two surfaces of a depth edge, and only there") {
  Scene s;
  wall_at(s, 6.0);
  s.begin_object(Family::wall, "test", {2, 0, 0});
  s.add(Footprint::box({2.1, 1.0}, 0, 0.1, 1.0), 0, 2.5);  // a pillar at 2 m covering y in [0, 2]
  LaserSpec l = LaserSpec::s300().noiseless();
  l.mixed_pixel_probability = 1.0;
  const ScanPair p = scan(s, l);
  LaserSpec ideal = l;
  ideal.mixed_pixel_probability = 0;
  const ScanPair q = scan(s, ideal);
  int mixed = 0;
  for (std::size_t i = 0; i < l.beams; ++i) {
    const bool edge = (i > 0 && std::abs(q.x[i - 1] - q.x[i]) > 0.3) || (i + 1 < l.beams && std::abs(q.x[i + 1] - q.x[i]) > 0.3);
    CAPTURE(i);
    if (!edge || q.x[i] > 4.0) {
      CHECK(p.x[i] == q.x[i]);  // away from an edge, or on its far side: the surface itself
    } else {
      mixed += p.x[i] > q.x[i];
      CHECK(p.x[i] >= q.x[i]);
      CHECK(p.x[i] <= 6.0 / std::cos(l.angle(i)) + 1e-4);
    }
  }
  CHECK(mixed >= 1);
}

TEST_CASE("grazing dropouts: a wall met nearly edge-on returns nothing, one met head-on is kept") {
  Scene s;
  s.begin_object(Family::wall, "test", {0, 1, 0});
  s.add(Footprint::box({5, 1.1}, 0, 20, 0.1), 0, 2.5);  // a wall along x at y = 1: grazing ahead, steep beside
  wall_at(s, 30.5);
  LaserSpec l = LaserSpec::s300(541).noiseless();
  l.grazing_dropout_probability = 1.0;
  const ScanPair p = scan(s, l);
  // Beams at 80 degrees to the left meet the side wall 10 degrees from its normal; beams 5-10 degrees
  // to the left meet it beyond 80 degrees from its normal (at 6-11 m).
  for (double a : {70.0, 80.0, 90.0}) {
    const std::size_t i = static_cast<std::size_t>(std::lround((deg(a) - l.angle_min()) / l.angle_increment));
    CHECK(std::isfinite(p.x[i]));
  }
  int lost = 0;
  for (double a = 5.5; a < 10; a += 0.5) {
    const std::size_t i = static_cast<std::size_t>(std::lround((deg(a) - l.angle_min()) / l.angle_increment));
    lost += std::isinf(p.x[i]);
    CHECK(p.y[i] == doctest::Approx(1.0 / std::sin(l.angle(i))).epsilon(1e-6));  // the truth keeps the wall
  }
  CHECK(lost >= 8);
}

TEST_CASE("angular jitter turns the laser, not the truth") {
  Scene s;
  s.begin_object(Family::wall, "test", {0, 0, 0});
  s.add(Footprint::box({3, -1.0}, 0, 0.05, 1.0), 0, 2.5);  // a post only to the right of straight ahead
  wall_at(s, 8.0);
  LaserSpec l = LaserSpec::s300().noiseless();
  l.angular_jitter = deg(2.0);
  const ScanPair still = scan(s, LaserSpec::s300().noiseless());
  int moved = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const ScanPair p = scan(s, l, {0, 0, 0}, seed);
    for (std::size_t i = 0; i < l.beams; ++i) {
      CHECK(p.y[i] <= p.x[i] + 1e-6);
      moved += p.x[i] != still.x[i];
    }
    // Where the laser misses the post that the grid beam would hit, the truth still has the post.
    for (std::size_t i = 0; i < l.beams; ++i)
      if (still.x[i] < 4 && p.x[i] > 4) CHECK(p.y[i] == doctest::Approx(still.y[i]));
  }
  CHECK(moved > 0);
}

TEST_CASE("a laser height range gives each scene its own height, the same for every scan of it") {
  std::istringstream in(
      "[sensor]\nlaser_height = 0.1..0.4\nlaser_increment_deg = 1\nmixed_pixel_probability = 0.5\n"
      "grazing_dropout_probability = 0.3\ngrazing_angle_deg = 75\nangular_jitter_deg = 0.2\n"
      "[split t]\nscenes = 1\nscans_per_scene = 1\n");
  const Recipe r = parse_recipe(in, "r.recipe");
  CHECK(r.laser.height == doctest::Approx(0.1));
  CHECK(r.laser.height_max == doctest::Approx(0.4));
  CHECK(r.laser.laser_increment == doctest::Approx(deg(1)));
  CHECK(r.laser.mixed_pixel_probability == 0.5);
  CHECK(r.laser.grazing_dropout_probability == doctest::Approx(0.3));
  CHECK(r.laser.grazing_angle == doctest::Approx(deg(75)));
  CHECK(r.laser.angular_jitter == doctest::Approx(deg(0.2)));
  // A table top at 0.28-0.32 m: seen by a laser mounted at 0.3, not by one at 0.2.
  Scene s;
  TableSize t;
  t.top_height = 0.32;
  t.top_thickness = 0.04;
  add_table(s, {3, 0, 0}, t, "low");
  wall_at(s, 6);
  int seen = 0, unseen = 0;
  for (double h : {0.2, 0.3}) {
    LaserSpec l = LaserSpec::s300().noiseless();
    l.height = h;
    const ScanPair p = scan(s, l);
    (p.x[63] < 3 ? seen : unseen) += 1;
  }
  CHECK(seen == 1);
  CHECK(unseen == 1);
  // The dataset's per-scene laser: in the range, fixed by the scene's seed, different across scenes.
  double lo = 1, hi = 0;
  for (std::uint64_t k = 0; k < 50; ++k) {
    const double h = scene_laser(r.laser, scene_seed(1, "t", k)).height;
    CHECK(h == scene_laser(r.laser, scene_seed(1, "t", k)).height);
    CHECK(h >= 0.1);
    CHECK(h <= 0.4);
    lo = std::min(lo, h), hi = std::max(hi, h);
  }
  CHECK(hi - lo > 0.2);
  CHECK(scene_laser(LaserSpec::s300(), 7).height == 0.21);  // no range: the recipe's height
}

TEST_CASE("a laser's reach: beyond it no return, the truth unchanged; a range gives each scene its own") {
  Scene s;
  wall_at(s, 8.0);
  LaserSpec l = LaserSpec::s300().noiseless();
  const ScanPair full = scan(s, l);
  CHECK(full.x[63] == doctest::Approx(8.0).epsilon(0.01));
  l.reach = 5.6;  // a short-range laser: the wall ahead at 8 m is out of its reach
  const ScanPair near = scan(s, l);
  CHECK(std::isinf(near.x[63]));
  CHECK(near.y[63] == doctest::Approx(full.y[63]));  // the truth still sees the wall
  l.reach = 10;
  CHECK(scan(s, l).x[63] == doctest::Approx(8.0).epsilon(0.01));

  std::istringstream in("[sensor]\nlaser_height = 0.1..0.4\nlaser_range = 4..12\n[split t]\nscenes = 1\nscans_per_scene = 1\n");
  const Recipe r = parse_recipe(in, "r.recipe");
  std::istringstream in_height("[sensor]\nlaser_height = 0.1..0.4\n[split t]\nscenes = 1\nscans_per_scene = 1\n");
  const Recipe rh = parse_recipe(in_height, "h.recipe");
  CHECK(r.laser.reach == doctest::Approx(4));
  CHECK(r.laser.reach_max == doctest::Approx(12));
  double lo = 100, hi = 0;
  for (std::uint64_t k = 0; k < 50; ++k) {
    const LaserSpec sl = scene_laser(r.laser, scene_seed(1, "t", k));
    CHECK(sl.reach == scene_laser(r.laser, scene_seed(1, "t", k)).reach);
    CHECK(sl.reach >= 4);
    CHECK(sl.reach <= 12);
    // The reach's own stream: each scene's height is the one it draws without a reach.
    CHECK(sl.height == scene_laser(rh.laser, scene_seed(1, "t", k)).height);
    CHECK(sl.height != r.laser.height);
    lo = std::min(lo, sl.reach), hi = std::max(hi, sl.reach);
  }
  CHECK(hi - lo > 5);
  CHECK(scene_laser(LaserSpec::s300(), 7).reach == 0);  // no key: max_range, nothing drawn

  std::istringstream bad("[sensor]\nmax_range = 30\nlaser_range = 10..40\n[split t]\nscenes = 1\nscans_per_scene = 1\n");
  CHECK_THROWS_WITH_AS(parse_recipe(bad, "bad.recipe"), doctest::Contains("exceeds max_range"), ConfigError);
}

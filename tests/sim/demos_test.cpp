// Named demo scenes: present, collision-free robot poses, and the hidden obstacles they show.
#include <doctest/doctest.h>

#include <set>

#include "hallucinate_sim/sim.hpp"

using namespace hallucinate::sim;

namespace {

ScanPair noiseless(const Scene& s, std::size_t beams = 126) {
  PairSimulator sim(s, LaserSpec::s300(beams).noiseless(), TruthSpec{});
  Rng rng(1);
  return sim.simulate(*s.robot, rng);
}

// Is point p inside any part that the laser at 0.21 m sees?
bool laser_sees(const Scene& s, Vec2 p) {
  for (const Part& part : s.parts)
    if (part.z_min <= 0.21 && part.z_max >= 0.21 && laser_visible(part.material) && distance_to(part.footprint, p) == 0)
      return true;
  return false;
}

}  // namespace

TEST_CASE("every demo scene exists by name with a free robot pose") {
  std::set<std::string> names;
  for (const DemoScene& d : demo_scenes()) {
    CAPTURE(d.name);
    CHECK(names.insert(d.name).second);
    const Scene s = d.make();
    CHECK(s.name == d.name);
    REQUIRE(s.robot);
    for (const Part& p : s.parts)
      if (p.z_max >= 0.05 && p.z_min <= 1.5) CHECK(distance_to(p.footprint, {s.robot->x, s.robot->y}) >= 0.3);
  }
  for (const char* required : {"table_across_corridor", "glass_door", "chair_alone", "table_blocking_door"})
    CHECK(names.count(required) == 1);
}

TEST_CASE("table blocking a door: the laser-height map lets the robot through, the truth does not") {
  const Scene s = *demo_scene("table_blocking_door");
  REQUIRE(s.goal);
  // The straight line from robot to goal crosses the wall at x = 6 through the doorway.
  const Vec2 a{s.robot->x, s.robot->y}, b = *s.goal;
  bool blocked = false, laser_blocked = false;
  for (int k = 0; k <= 2000; ++k) {
    const Vec2 p = a + (k / 2000.0) * (b - a);
    blocked |= occupied(s, p);
    laser_blocked |= laser_sees(s, p);
  }
  CHECK(blocked);
  CHECK_FALSE(laser_blocked);
  // Straight ahead the laser sees through the doorway to the far wall at x = 11; the truth
  // stops at the table top's near edge x = 5.45 - 0.35.
  const ScanPair p = noiseless(s);
  const double th = LaserSpec::s300().angle(63);
  CHECK(p.x[63] == doctest::Approx((11.0 - 1.5) / std::cos(th)).epsilon(1e-6));
  CHECK(p.y[63] == doctest::Approx((5.1 - 1.5) / std::cos(th)).epsilon(1e-6));
}

TEST_CASE("table across a corridor: ahead x reaches the end wall, y the table edge") {
  const Scene s = *demo_scene("table_across_corridor");
  const ScanPair p = noiseless(s);
  const double th = LaserSpec::s300().angle(63);
  CHECK(p.x[63] == doctest::Approx((14.0 - 2.0) / std::cos(th)).epsilon(1e-6));
  CHECK(p.y[63] == doctest::Approx((6.0 - 0.4 - 2.0) / std::cos(th)).epsilon(1e-6));
}

TEST_CASE("glass door: ahead x reaches the far wall, y the glass leaf") {
  const Scene s = *demo_scene("glass_door");
  const ScanPair p = noiseless(s);
  const double th = LaserSpec::s300().angle(63);
  CHECK(p.x[63] == doctest::Approx((9.0 - 2.5) / std::cos(th)).epsilon(1e-6));
  CHECK(p.y[63] == doctest::Approx((4.99 - 2.5) / std::cos(th)).epsilon(1e-6));
}

TEST_CASE("demo writer: svg, scans and geometry per scene, into the folder given") {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / "hallucinate_sim_test_demos";
  fs::remove_all(d);
  write_demos(d.string(), 720, 2018, {"chair_alone"}, nullptr);
  for (const char* f : {"chair_alone.svg", "chair_alone_x.txt", "chair_alone_y.txt", "chair_alone.scene"})
    CHECK(fs::exists(d / f));
  std::ifstream x(d / "chair_alone_x.txt");
  std::string tok;
  std::size_t n = 0;
  while (x >> tok) ++n;
  CHECK(n == 720);
}

// Clutter (the `clutter` mix key, docs/dataset.md): bins and boxes the laser sees whole, stands whose
// truth is their pole alone, plants whose leaves overhang their pot; placed last, so a mix keeps
// every object it drew before. Expected ranges come from hand geometry at known poses.
#include <doctest/doctest.h>

#include <cmath>
#include <set>
#include <sstream>
#include <string>

#include "hallucinate_sim/sim.hpp"

using namespace hallucinate::sim;

namespace {

// A noiseless S300 scan from the origin with `c` 3 m ahead (turned by yaw) before a wall at 6 m: laser
// and truth on the beam that points straight ahead.
struct Ahead {
  double laser, truth;
};
Ahead ahead_of(const ClutterSize& c, double yaw = 0) {
  Scene s;
  s.begin_object(Family::wall, "test", {6, 0, 0});
  s.add(Footprint::box({6.1, 0}, 0, 0.1, 20), 0, 2.5);
  add_clutter(s, {3, 0, yaw}, c);
  const LaserSpec l = LaserSpec::s300();
  const auto i = static_cast<std::size_t>(std::lround((0.0 - l.angle_min()) / l.angle_increment));
  PairSimulator sim(s, l.noiseless(), TruthSpec{});
  Rng rng(1);
  const ScanPair p = sim.simulate({0, 0, 0}, rng);
  return {p.x[i], p.y[i]};
}

}  // namespace

TEST_CASE("clutter: a bin is seen whole, a stand's truth is its pole, a plant's leaves overhang its pot") {
  SUBCASE("bin") {
    ClutterSize c;
    c.kind = ClutterKind::bin;
    c.hx = c.hy = 0.2;
    c.height = 0.6;
    const Ahead p = ahead_of(c);
    CHECK(p.laser == doctest::Approx(2.8).epsilon(1e-3));
    CHECK(p.truth == doctest::Approx(2.8).epsilon(1e-3));
  }
  SUBCASE("box: turned a quarter, its long side faces the robot, seen whole") {
    ClutterSize c;
    c.kind = ClutterKind::box;
    c.hx = 0.4;  // along its length: across the beam once turned
    c.hy = 0.2;  // its depth: along the beam once turned
    c.height = 0.8;
    const Ahead p = ahead_of(c, 1.5707963267948966);
    CHECK(p.laser == doctest::Approx(2.8).epsilon(1e-3));
    CHECK(p.truth == doctest::Approx(2.8).epsilon(1e-3));
  }
  SUBCASE("stand: the base lies below eps, so laser and truth both meet the pole") {
    ClutterSize c;
    c.kind = ClutterKind::stand;
    c.hx = c.hy = 0.03;
    c.height = 1.8;
    c.base_radius = 0.2;
    c.base_height = 0.03;
    const Ahead p = ahead_of(c);
    CHECK(p.laser == doctest::Approx(2.97).epsilon(1e-3));
    CHECK(p.truth == doctest::Approx(2.97).epsilon(1e-3));
  }
  SUBCASE("plant: the laser meets the pot, the truth the leaves") {
    ClutterSize c;
    c.kind = ClutterKind::plant;
    c.hx = c.hy = 0.15;
    c.height = 0.4;
    c.leaves_radius = 0.4;
    c.leaves_top = 1.2;
    const Ahead p = ahead_of(c);
    CHECK(p.laser == doctest::Approx(2.85).epsilon(1e-3));
    CHECK(p.truth == doctest::Approx(2.6).epsilon(1e-3));
  }
}

TEST_CASE("random clutter: all four kinds, in their ranges, none of the held-out styles' shapes") {
  std::set<std::string> kinds;
  for (std::uint64_t k = 0; k < 400; ++k) {
    Rng r(scene_seed(9, "clutter", k));
    Scene s;
    const ClutterSize c = random_clutter(r);
    add_clutter(s, {0, 0, 0.3}, c);
    REQUIRE(s.objects.size() == 1);
    CHECK(s.objects[0].family == Family::clutter);
    kinds.insert(s.objects[0].variant);
    // One solid thing from the floor: nothing stands on two uprights or on a panel (the held-out
    // cantilever chair's and trestle table's signatures); a round thing is one part over another.
    double top = 0;
    for (const Part& p : s.parts) top = std::max(top, p.z_max);
    CHECK(top <= 1.9 + 1e-12);
    switch (c.kind) {
      case ClutterKind::bin:
      case ClutterKind::box:
        REQUIRE(s.parts.size() == 1);
        CHECK(s.parts[0].z_min == 0);
        CHECK(s.parts[0].z_max >= 0.3);  // above every laser height the default recipes draw (0.21)
        break;
      case ClutterKind::stand:
        REQUIRE(s.parts.size() == 2);
        CHECK(s.parts[0].z_max < TruthSpec{}.eps);  // the foot: below the truth's band
        CHECK(s.parts[1].footprint.radius <= 0.03);
        break;
      case ClutterKind::plant:
        REQUIRE(s.parts.size() == 2);
        CHECK(s.parts[0].z_max >= 0.25);
        CHECK(s.parts[1].footprint.radius > s.parts[0].footprint.radius);
        CHECK(s.parts[1].z_min == s.parts[0].z_max);
        break;
    }
  }
  CHECK(kinds == std::set<std::string>{"bin", "box", "stand", "plant"});
}

TEST_CASE("a mix's clutter is placed last: the scene without it is the scene with it, less the clutter") {
  MixSpec plain;
  plain.tables_free = {1, 2};
  plain.chairs_free = {1, 3};
  MixSpec cluttered = plain;
  cluttered.clutter = {3, 8};
  std::size_t placed = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Scene a = generate_scene(plain, seed), b = generate_scene(cluttered, seed);
    REQUIRE(b.objects.size() >= a.objects.size());
    for (std::size_t k = 0; k < a.objects.size(); ++k) {
      CHECK(b.objects[k].variant == a.objects[k].variant);
      CHECK(b.objects[k].pose.x == a.objects[k].pose.x);
    }
    for (std::size_t k = a.objects.size(); k < b.objects.size(); ++k) CHECK(b.objects[k].family == Family::clutter);
    for (const ObjectInfo& o : a.objects) CHECK(o.family != Family::clutter);
    placed += b.objects.size() - a.objects.size();
  }
  CHECK(placed >= 20 * 3 / 2);  // most of what was asked found room
}

TEST_CASE("clutter is read from a recipe, and a count out of range is refused") {
  std::istringstream ok("[mix a]\nclutter = 2..5\n[split s]\nmix = a\nscenes = 1\nscans_per_scene = 1\n");
  const Recipe r = parse_recipe(ok, "r.recipe");
  CHECK(r.mixes.at("a").clutter.lo == 2);
  CHECK(r.mixes.at("a").clutter.hi == 5);
  CHECK(MixSpec{}.clutter.hi == 0);
  std::istringstream bad("[mix a]\nclutter = 0..40\n[split s]\nmix = a\nscenes = 1\nscans_per_scene = 1\n");
  CHECK_THROWS(parse_recipe(bad, "bad.recipe"));
}

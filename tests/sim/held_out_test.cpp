// The held-out styles (trestle tables, cantilever chairs, the L-shaped corridor; docs/navigation.md)
// are drawn by the held-out test recipe and the navigation scenarios, and by no training split.
#include <doctest/doctest.h>

#include <set>
#include <string>

#include "hallucinate_sim/populate.hpp"
#include "hallucinate_sim/scenarios.hpp"

using namespace hallucinate::sim;

namespace {

const std::string recipes = HALLUCINATE_SIM_RECIPES;

bool draws_l_corridor(const MixSpec& m) {
  for (const auto& [name, weight] : m.layout)
    if (name == "l_corridor" && weight > 0) return true;
  return false;
}

// The variants of every object of the first `scenes` scenes of a split.
std::set<std::string> variants(const Recipe& rec, const SplitSpec& split, int scenes) {
  std::set<std::string> out;
  for (int k = 0; k < scenes; ++k) {
    const Scene s = generate_scene(rec.mixes.at(split.mix), scene_seed(rec.seed, split.name, static_cast<std::uint64_t>(k)));
    for (const ObjectInfo& o : s.objects) out.insert(o.variant);
  }
  return out;
}
bool any_starts_with(const std::set<std::string>& names, const std::string& prefix) {
  for (const std::string& n : names)
    if (n.compare(0, prefix.size(), prefix) == 0) return true;
  return false;
}

}  // namespace

TEST_CASE("no training or validation split of the shipped recipes draws a held-out style") {
  for (const char* file : {"default.recipe", "tables_passages.recipe"}) {
    const Recipe rec = load_recipe(recipes + "/" + file);
    for (const SplitSpec& split : rec.splits) {
      if (split.name.compare(0, 4, "test") == 0) continue;
      CAPTURE(file);
      CAPTURE(split.name);
      const MixSpec& m = rec.mixes.at(split.mix);
      CHECK(m.trestle_table_probability == 0);
      CHECK(m.cantilever_chair_probability == 0);
      CHECK_FALSE(draws_l_corridor(m));
      const std::set<std::string> v = variants(rec, split, 20);
      CHECK_FALSE(any_starts_with(v, "trestle_"));
      CHECK_FALSE(any_starts_with(v, "cantilever_"));
    }
  }
}

TEST_CASE("the held-out recipe draws the held-out styles and layout") {
  const Recipe rec = load_recipe(recipes + "/held_out.recipe");
  bool styles = false, layout = false;
  for (const SplitSpec& split : rec.splits) {
    const std::set<std::string> v = variants(rec, split, 20);
    if (split.name == "test_held_out_styles") {
      styles = true;
      CHECK(any_starts_with(v, "trestle_"));
      CHECK(any_starts_with(v, "cantilever_"));
      CHECK_FALSE(any_starts_with(v, "four_legs_"));  // every table and chair is of the held-out style
    }
    if (split.name == "test_held_out_layout") {
      layout = true;
      const MixSpec& m = rec.mixes.at(split.mix);
      REQUIRE(m.layout.size() == 1);
      CHECK(m.layout[0].first == "l_corridor");
    }
  }
  CHECK(styles);
  CHECK(layout);
}

TEST_CASE("an L-shaped corridor: the robot's free space has both legs and nothing stands in them twice") {
  MixSpec m;
  m.layout = {{"l_corridor", 1}};
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Scene s = generate_scene(m, seed);
    REQUIRE(s.free_space.size() == 2);
    const Region& a = s.free_space[0];
    const Region& b = s.free_space[1];
    // Leg B stands on the end of leg A: same x extent at the join, then runs on along +y.
    CHECK(b.x1 == doctest::Approx(a.x1));
    CHECK(b.y0 == doctest::Approx(a.y1));
    CHECK(b.y1 > b.y0 + 2.9);
    // The middle of each leg is not inside any wall.
    for (const Region& g : {a, b}) {
      const Vec2 mid{0.5 * (g.x0 + g.x1), 0.5 * (g.y0 + g.y1)};
      for (const Part& p : s.parts)
        if (s.objects[p.object].family == Family::wall) CHECK(distance_to(p.footprint, mid) > 0.3);
    }
  }
}

TEST_CASE("navigation scenarios in held-out styles use only trestle tables and cantilever chairs") {
  for (const ScenarioFamily& f : scenario_families()) {
    if (!f.has_held_out) continue;
    for (int k = 0; k < 20; ++k) {
      Rng r(scene_seed(5, f.name, static_cast<std::uint64_t>(k)));
      const auto s = f.make(r, Styles::held_out);
      if (!s) continue;
      for (const ObjectInfo& o : s->objects) {
        if (o.family != Family::table && o.family != Family::chair) continue;
        CAPTURE(f.name);
        CHECK(o.variant.compare(0, o.family == Family::table ? 8 : 11, o.family == Family::table ? "trestle_" : "cantilever_") == 0);
      }
    }
  }
}

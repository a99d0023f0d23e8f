// The held-out styles (trestle tables, cantilever chairs, the L-shaped corridor; docs/navigation.md)
// are drawn by the held-out test recipe and the navigation scenarios, and by no training split.
#include <doctest/doctest.h>

#include <algorithm>
#include <set>
#include <string>
#include <utility>
#include <vector>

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

// The tables and chairs of the first 20 draws of every navigation family (those with a held-out
// version only, if asked) in one style: (family name, object).
std::vector<std::pair<std::string, ObjectInfo>> scenario_furniture(Styles styles, bool held_out_families_only) {
  std::vector<std::pair<std::string, ObjectInfo>> out;
  for (const ScenarioFamily& f : scenario_families()) {
    if (held_out_families_only && !f.has_held_out) continue;
    for (int k = 0; k < 20; ++k) {
      Rng r(scene_seed(5, f.name, static_cast<std::uint64_t>(k)));
      const auto s = f.make(r, styles);
      if (!s) continue;
      for (const ObjectInfo& o : s->objects)
        if (o.family == Family::table || o.family == Family::chair) out.emplace_back(f.name, o);
    }
  }
  return out;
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
  for (const auto& [family, o] : scenario_furniture(Styles::held_out, true)) {
    CAPTURE(family);
    CHECK(o.variant.compare(0, o.family == Family::table ? 8 : 11, o.family == Family::table ? "trestle_" : "cantilever_") == 0);
  }
}

namespace {

// The parts of one object in the band a laser 0.1-0.3 m above the floor sees (below every varied
// top and seat: those start 0.34 m up and higher).
std::vector<const Part*> parts_in_laser_band(const Scene& s, std::size_t object) {
  std::vector<const Part*> out;
  for (const Part& p : s.parts)
    if (p.object == object && p.z_min < 0.3 && p.z_max > 0.1) out.push_back(&p);
  return out;
}
// Half the larger side of a part's footprint (a circle's radius).
double half_extent(const Footprint& f) {
  if (f.kind == Footprint::Kind::circle) return f.radius;
  double lo_x = 1e9, hi_x = -1e9, lo_y = 1e9, hi_y = -1e9;
  for (std::size_t v = 0; v < f.vertex_count; ++v) {
    lo_x = std::min(lo_x, f.vertices[v].x), hi_x = std::max(hi_x, f.vertices[v].x);
    lo_y = std::min(lo_y, f.vertices[v].y), hi_y = std::max(hi_y, f.vertices[v].y);
  }
  return 0.5 * std::max(hi_x - lo_x, hi_y - lo_y);
}

}  // namespace

// The varied style is for training, so it must not draw the held-out styles by another name: what the
// laser sees of a varied table is posts or columns (never a panel across an end, the trestle's), of a
// varied chair at least three legs or a swivel column (never the cantilever's two uprights alone).
TEST_CASE("the varied tables and chairs: other supports than the seen styles, none of the held-out ones") {
  std::set<std::string> tables, chairs;
  for (std::uint64_t k = 0; k < 400; ++k) {
    Rng r(scene_seed(9, "varied", k));
    Scene s;
    const TableSize t = random_varied_table(r);
    add_table(s, {0, 0, 0.3}, t, table_support_name(t));
    const ChairSize c = random_varied_chair(r);
    add_chair(s, {3, 0, 0.3}, c, chair_support_name(c));
    REQUIRE(s.objects.size() == 2);
    CHECK_FALSE(t.trestle);
    CHECK_FALSE(c.cantilever);
    tables.insert(s.objects[0].variant);
    chairs.insert(s.objects[1].variant);
    const auto table_band = parts_in_laser_band(s, 0);
    CHECK(table_band.size() >= 1);
    for (const Part* p : table_band) CHECK(half_extent(p->footprint) <= 0.1);
    const auto chair_band = parts_in_laser_band(s, 1);
    CHECK(chair_band.size() >= (c.swivel ? 1u : 3u));
    for (const Part* p : chair_band) CHECK(half_extent(p->footprint) <= 0.05);
    // Every part holds the top up from below it: nothing above the top but the chair's back.
    for (const Part& p : s.parts) CHECK(p.z_max <= (p.object == 0 ? t.top_height : c.seat_height + c.back_height) + 1e-12);
  }
  for (const char* name : {"four_legs", "pedestal", "six_legs", "twin_columns", "t_legs"}) {
    CAPTURE(name);
    CHECK(tables.count(name) == 1);
  }
  for (const char* name : {"four_legs", "swivel", "stool"}) {
    CAPTURE(name);
    CHECK(chairs.count(name) == 1);
  }
}

TEST_CASE("navigation scenarios in the varied style draw no held-out style, and the varied supports") {
  std::set<std::string> names;
  for (const auto& [family, o] : scenario_furniture(Styles::varied, false)) names.insert(o.variant);
  CHECK_FALSE(any_starts_with(names, "trestle_"));
  CHECK_FALSE(any_starts_with(names, "cantilever_"));
  CHECK(any_starts_with(names, "six_legs"));
  CHECK(any_starts_with(names, "twin_columns"));
  CHECK(any_starts_with(names, "t_legs"));
  CHECK(any_starts_with(names, "stool"));
}

TEST_CASE("a recipe's varied_furniture_probability draws the varied style in its scenes") {
  MixSpec m;
  m.varied_furniture_probability = 1;
  m.tables_free = {2, 2};
  m.chairs_free = {2, 3};
  std::set<std::string> v;
  for (std::uint64_t seed = 1; seed <= 30; ++seed)
    for (const ObjectInfo& o : generate_scene(m, seed).objects) v.insert(o.variant);
  CHECK(any_starts_with(v, "six_legs_"));
  CHECK(any_starts_with(v, "twin_columns_"));
  CHECK(any_starts_with(v, "t_legs_"));
  CHECK(any_starts_with(v, "stool_"));
  CHECK_FALSE(any_starts_with(v, "trestle_"));
  CHECK_FALSE(any_starts_with(v, "cantilever_"));
}

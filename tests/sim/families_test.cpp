// Object families and the randomised scenes: the ranges and placements hold.
#include <doctest/doctest.h>

#include "hallucinate_sim/sim.hpp"

using namespace hallucinate::sim;

namespace {

const Recipe& default_recipe() {
  static const Recipe r = load_recipe(std::string(HALLUCINATE_SIM_RECIPES) + "/default.recipe");
  return r;
}

// The recipe the shipped model is trained on: the default splits plus tables across passages.
const Recipe& passages_recipe() {
  static const Recipe r = load_recipe(std::string(HALLUCINATE_SIM_RECIPES) + "/tables_passages.recipe");
  return r;
}

std::vector<Scene> scenes_of(const std::string& split, int count, const Recipe& r = default_recipe()) {
  for (const SplitSpec& s : r.splits)
    if (s.name == split) {
      std::vector<Scene> out;
      for (int k = 0; k < count; ++k) out.push_back(generate_scene(r.mixes.at(s.mix), scene_seed(r.seed, split, k), split + "/" + std::to_string(k)));
      return out;
    }
  FAIL("no split " << split);
  return {};
}

// Parts of object k.
std::vector<const Part*> parts_of(const Scene& s, std::size_t k) {
  std::vector<const Part*> out;
  for (const Part& p : s.parts)
    if (p.object == k) out.push_back(&p);
  return out;
}

}  // namespace

TEST_CASE("tables: top at 0.70-0.78 m above legs or a pedestal; chairs: legs, seat, back") {
  std::size_t tables = 0, chairs = 0;
  for (const Scene& s : scenes_of("train", 60)) {
    for (std::size_t k = 0; k < s.objects.size(); ++k) {
      const auto parts = parts_of(s, k);
      if (s.objects[k].family == Family::table) {
        ++tables;
        double top = 0;
        for (const Part* p : parts) top = std::max(top, p->z_max);
        CHECK(top >= 0.70);
        CHECK(top <= 0.78);
        CHECK((parts.size() == 5 || parts.size() == 3));  // top + 4 legs, or top + column + foot
      }
      if (s.objects[k].family == Family::chair) {
        ++chairs;
        // Something reaches the floor, something is at seat height, the back rises above it.
        bool floor = false, back = false;
        for (const Part* p : parts) {
          floor |= p->z_min <= 0.1;
          back |= p->z_max > 0.7;
        }
        CHECK(floor);
        CHECK(back);
      }
    }
  }
  CHECK(tables > 30);
  CHECK(chairs > 30);
}

TEST_CASE("perpendicular-table split: tables with their long axis along a wall normal, end at the wall") {
  std::size_t checked = 0;
  for (const Scene& s : scenes_of("test_perpendicular_tables", 30)) {
    std::size_t here = 0;
    for (std::size_t k = 0; k < s.objects.size(); ++k) {
      const ObjectInfo& o = s.objects[k];
      if (o.family != Family::table || o.variant.find("perpendicular") == std::string::npos) continue;
      ++here;
      // Walls are axis-aligned in generated layouts: the table's axis is too.
      const double c = std::abs(std::cos(o.pose.yaw)), sn = std::abs(std::sin(o.pose.yaw));
      CHECK(std::min(c, sn) < 1e-9);
      // One short end is within 0.3 m (the largest gap drawn) of a wall face. Glass panes are
      // 0.6 of the wall thickness (<= 0.25 m), so their face may sit 0.2 * 0.25 m further back.
      const Footprint& top = parts_of(s, k)[0]->footprint;
      double half_len = 0;
      for (std::size_t v = 0; v < top.vertex_count; ++v)
        half_len = std::max(half_len, std::abs(dot(top.vertices[v] - top.centre, rotate({1, 0}, o.pose.yaw))));
      double nearest = inf;
      for (double sign : {-1.0, 1.0}) {
        const Vec2 end = top.centre + (sign * half_len) * rotate({1, 0}, o.pose.yaw);
        for (const Part& p : s.parts) {
          const Family f = s.objects[p.object].family;
          if (f == Family::wall || f == Family::glass_wall || f == Family::window)
            nearest = std::min(nearest, distance_to(p.footprint, end));
        }
      }
      CHECK(nearest <= 0.3 + 0.2 * 0.25 + 1e-6);
      ++checked;
    }
    if (here == 0) MESSAGE("scene " << s.name << " objects " << s.objects.size());
    CHECK(here >= 1);
  }
  CHECK(checked >= 30);
}

TEST_CASE("lone-object split: every scene has a chair at least 1 m from any wall") {
  for (const Scene& s : scenes_of("test_lone_objects", 30)) {
    bool lone = false;
    for (std::size_t k = 0; k < s.objects.size(); ++k) {
      if (s.objects[k].family != Family::chair) continue;
      double nearest = inf;
      const Vec2 c{s.objects[k].pose.x, s.objects[k].pose.y};
      for (const Part& p : s.parts)
        if (s.objects[p.object].family == Family::wall) nearest = std::min(nearest, distance_to(p.footprint, c));
      lone |= nearest >= 1.0;
    }
    CHECK(lone);
  }
}

TEST_CASE("glass split: every scene has glass the laser cannot see") {
  for (const Scene& s : scenes_of("test_glass", 30)) {
    std::size_t glass = 0;
    for (const Part& p : s.parts) glass += p.material == Material::glass && p.z_min <= 0.21 && p.z_max >= 0.21;
    CHECK(glass >= 1);
  }
}

TEST_CASE("sampled robot poses keep the robot radius clear of every obstacle") {
  const Recipe& r = default_recipe();
  Rng rng(9);
  for (const Scene& s : scenes_of("val", 20)) {
    for (int k = 0; k < 20; ++k) {
      const auto p = sample_pose(s, r.truth, r.laser, 0.5, rng);
      REQUIRE(p);
      for (const Part& part : s.parts)
        if (part.z_max >= r.truth.eps && part.z_min <= r.truth.robot_height)
          CHECK(distance_to(part.footprint, {p->x, p->y}) >= r.truth.robot_radius);
    }
  }
}

namespace {

// Whether point p lies in a wall, glass or not (not in a door leaf: a closed door still stands in
// a doorway, and the doorway is what this looks for).
bool in_wall(const Scene& s, Vec2 p) {
  for (const Part& part : s.parts) {
    const Family f = s.objects[part.object].family;
    if ((f == Family::wall || f == Family::glass_wall || f == Family::window) && distance_to(part.footprint, p) == 0) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("tables across doorways: the top spans a doorway, the legs stand beyond both jambs") {
  std::size_t tables = 0;
  for (const Scene& s : scenes_of("train_doorway_tables", 40, passages_recipe())) {
    for (std::size_t k = 0; k < s.objects.size(); ++k) {
      if (s.objects[k].variant != "four_legs_over_doorway") continue;
      ++tables;
      CHECK(s.objects[k].family == Family::table);
      const auto parts = parts_of(s, k);
      REQUIRE(parts.size() == 5);  // top + 4 legs
      const Pose2D c = s.objects[k].pose;
      const Vec2 u{std::cos(c.yaw), std::sin(c.yaw)}, n{-u.y, u.x};
      // The legs' extent along the long axis and the top's half width across it.
      double leg_lo = inf, leg_hi = -inf, half_width = 0;
      for (const Part* p : parts) {
        if (p->footprint.kind == Footprint::Kind::circle) {
          const double t = (p->footprint.centre.x - c.x) * u.x + (p->footprint.centre.y - c.y) * u.y;
          leg_lo = std::min(leg_lo, t), leg_hi = std::max(leg_hi, t);
        } else {
          for (std::size_t v = 0; v < p->footprint.vertex_count; ++v)
            half_width = std::max(half_width, std::abs((p->footprint.vertices[v].x - c.x) * n.x + (p->footprint.vertices[v].y - c.y) * n.y));
        }
      }
      // On one side, a wall within 0.45 m of the long edge with a doorway's opening (at least 0.7 m:
      // the narrowest door, 0.8 m, less a glass wall's frame) whose jambs both lie between the legs.
      bool spans = false;
      for (const double side : {-1.0, 1.0}) {
        auto wall_behind = [&](double t) {
          for (double d = half_width; d <= half_width + 0.45; d += 0.01)
            if (in_wall(s, {c.x + t * u.x + side * d * n.x, c.y + t * u.y + side * d * n.y})) return true;
          return false;
        };
        bool jamb = false;  // a wall seen since the first leg
        double open = 0;
        for (double t = leg_lo; t <= leg_hi; t += 0.01) {
          if (!wall_behind(t)) {
            open += 0.01;
            continue;
          }
          spans |= jamb && open >= 0.7;  // an opening closed by walls on both sides
          jamb = true, open = 0;
        }
      }
      CHECK_MESSAGE(spans, s.name << ": table " << k << " does not span a doorway");
    }
  }
  CHECK(tables >= 30);
}

TEST_CASE("no table spans a doorway unless the mix asks: the default splits have none") {
  for (const Scene& s : scenes_of("train", 60))
    for (const ObjectInfo& o : s.objects) CHECK(o.variant != "four_legs_over_doorway");
}

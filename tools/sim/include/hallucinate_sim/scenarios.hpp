// Navigation scenarios (docs/navigation.md): small scenes each with a robot pose and a goal straight
// ahead, built for the navigation benchmark (tools/navbench) and for nothing else, so no training split
// holds them. "Blocked" families hide an obstacle on the straight path to the goal (a table top above
// the legs the laser sees, a glass door); "free" families leave the path truly free but make it look
// tight (an open door, tables and chairs beside the path). Each family can also be drawn in held-out
// styles: a trestle table, a cantilever chair and an L-shaped corridor, which no training recipe draws.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hallucinate_sim/config.hpp"
#include "hallucinate_sim/families.hpp"
#include "hallucinate_sim/laser.hpp"

namespace hallucinate::sim {

// Which object styles and layouts a scenario is built from. `varied` (more tables and chairs than the
// seen styles, none of the held-out ones; families.hpp) is for training scenes only: the benchmark
// itself draws seen and held-out.
enum class Styles { seen, held_out, varied };

struct ScenarioFamily {
  const char* name;
  bool blocked;         // a hidden obstacle lies on the straight path to the goal
  bool has_held_out;    // the family has a held-out-style version
  const char* description;
  // Builds one candidate scene (robot and goal set); nullopt when this draw does not fit.
  std::optional<Scene> (*make)(Rng&, Styles);
};

namespace scenario_detail {

constexpr double wall_height = 2.6;

inline void wall(Scene& s, Vec2 a, Vec2 b, double t, Material m = Material::solid) {
  s.begin_object(m == Material::glass ? Family::glass_wall : Family::wall, "inner",
                 {0.5 * (a.x + b.x), 0.5 * (a.y + b.y), std::atan2(b.y - a.y, b.x - a.x)});
  add_wall(s, a, b, t, wall_height, m);
}
// Closed box of walls whose inner faces are x0..x1, y0..y1.
inline void box_room(Scene& s, double x0, double y0, double x1, double y1, double t) {
  const double e = 0.5 * t;
  wall(s, {x0 - e, y0 - e}, {x1 + e, y0 - e}, t);
  wall(s, {x1 + e, y0 - e}, {x1 + e, y1 + e}, t);
  wall(s, {x1 + e, y1 + e}, {x0 - e, y1 + e}, t);
  wall(s, {x0 - e, y1 + e}, {x0 - e, y0 - e}, t);
}
// An L-shaped corridor (leg A [0,L1] x [0,C] along x, leg B [L1-C,L1] x [C,C+L2] turning left).
inline void l_corridor(Scene& s, double L1, double L2, double C, double t) {
  const std::array<Vec2, 6> c = l_corridor_centre_line(L1, L2, C, t);
  for (std::size_t w = 0; w < c.size(); ++w) wall(s, c[w], c[(w + 1) % c.size()], t);
}

// Two rooms side by side, A [0,Wa] x [0,D] and B [Wa+t, Wa+t+Wb] x [0,D], joined by a doorway
// [yd - w/2, yd + w/2] in the wall between them.
struct TwoRooms {
  double Wa, Wb, D, t, yd, w;
  double wall_x() const { return Wa + 0.5 * t; }  // the dividing wall's centre line
  double b0() const { return Wa + t; }             // room B's first x
};
inline TwoRooms two_rooms(Scene& s, Rng& r, FloatRange door_width) {
  TwoRooms g;
  g.Wa = r.uniform(4.5, 7.0);
  g.Wb = r.uniform(3.5, 6.0);
  g.D = r.uniform(4.0, 7.0);
  g.t = r.uniform(0.1, 0.25);
  g.w = r.uniform(door_width.lo, door_width.hi);
  g.yd = r.uniform(1.2 + 0.5 * g.w, g.D - 1.2 - 0.5 * g.w);
  box_room(s, 0, 0, g.Wa + g.t + g.Wb, g.D, g.t);
  // The two jambs' pieces end exactly at the doorway (add_wall would overrun into it).
  const double x = g.wall_x(), e = 0.5 * g.t, lo = g.yd - 0.5 * g.w, hi = g.yd + 0.5 * g.w;
  s.begin_object(Family::wall, "inner", {x, 0.5 * (lo - e), pi / 2});
  s.add(Footprint::box({x, 0.5 * (lo - e)}, pi / 2, 0.5 * (lo + e), e), 0, wall_height);
  s.begin_object(Family::wall, "inner", {x, 0.5 * (hi + g.D + e), pi / 2});
  s.add(Footprint::box({x, 0.5 * (hi + g.D + e)}, pi / 2, 0.5 * (g.D + e - hi), e), 0, wall_height);
  s.free_space = {{0, 0, g.Wa, g.D}, {g.b0(), 0, g.b0() + g.Wb, g.D}};
  return g;
}
// An open door leaf in the doorway, swung into room B or A (or no leaf at all).
inline void open_door(Scene& s, Rng& r, const TwoRooms& g) {
  if (r.chance(0.2)) return;
  const bool hinge_low = r.chance(0.5);
  const Vec2 hinge{g.wall_x() + (r.chance(0.5) ? 0.5 : -0.5) * g.t, g.yd + (hinge_low ? -0.5 : 0.5) * g.w};
  const double closed_yaw = hinge_low ? pi / 2 : -pi / 2;
  const bool into_b = hinge.x > g.wall_x();
  // Counter-clockwise from +y (hinge low) turns towards -x: swing the leaf into its own room.
  const double sign = (hinge_low == into_b) ? -1.0 : 1.0;
  add_door(s, hinge, closed_yaw, g.w, sign * deg(r.uniform(80, 100)), r.chance(0.7) ? DoorLeaf::solid : DoorLeaf::glass_panel);
}

inline TableSize table_of(Rng& r, Styles st, bool allow_pedestal) {
  if (st == Styles::held_out) return random_trestle_table(r);
  if (st == Styles::varied) {
    TableSize t = random_varied_table(r);
    while (t.pedestal && !allow_pedestal) t = random_varied_table(r);  // 15 % pedestals: ends quickly
    return t;
  }
  return random_table(r, allow_pedestal && r.chance(0.3));
}
inline ChairSize chair_of(Rng& r, Styles st) {
  if (st == Styles::held_out) return random_cantilever_chair(r);
  if (st == Styles::varied) return random_varied_chair(r);
  return random_chair(r, r.chance(0.4));
}
inline std::string table_variant(const TableSize& t, const char* where) {
  return table_support_name(t) + "_" + where;
}
inline std::string chair_variant(const ChairSize& c, const char* where) {
  return chair_support_name(c) + "_" + where;
}
// Half the distance between the outer edges of a table's supports along its length: legs or panels.
inline double support_half_span(const TableSize& t) {
  if (t.trestle) return 0.5 * t.length - t.panel_inset;
  if (t.twin_columns) return 0.3 * t.length + t.column_radius;
  return 0.5 * t.length - t.leg_inset + t.leg_radius;
}
// The thickness of one support along the table's length.
inline double support_thickness(const TableSize& t) {
  return t.trestle ? t.panel_thickness : t.twin_columns ? 2 * t.column_radius : 2 * t.leg_radius;
}
// The robot at `robot` facing the goal, give or take a few degrees.
inline void aim(Scene& s, Vec2 robot, Vec2 goal, Rng& r) {
  s.robot = Pose2D{robot.x, robot.y, std::atan2(goal.y - robot.y, goal.x - robot.x) + r.uniform(-0.08, 0.08)};
  s.goal = goal;
}

// ------------------------------------------------------------------ blocked families
inline std::optional<Scene> table_across_doorway(Rng& r, Styles st) {
  Scene s;
  const TwoRooms g = two_rooms(s, r, {0.8, 1.1});
  open_door(s, r, g);
  TableSize t = table_of(r, st, false);
  t.length = g.w + r.uniform(st == Styles::held_out ? 0.7 : 0.3, 1.1);
  t.width = std::min(t.width, 0.9);
  // The supports' inner edges stand at least 0.03 m beyond both jambs.
  const double offset = r.uniform(-0.1, 0.1);
  if (support_half_span(t) - support_thickness(t) - std::abs(offset) < 0.5 * g.w + 0.03)
    return std::nullopt;
  const double gap = r.uniform(0.02, 0.35);
  const Pose2D p{g.Wa - gap - 0.5 * t.width, g.yd + offset, pi / 2 + r.uniform(-0.04, 0.04)};
  add_table(s, p, t, table_variant(t, "across_doorway"));
  // The robot 0.8-3.5 m before the table's near edge: some hidden beams within 1.5 m, some beyond.
  const double edge = g.Wa - gap - t.width;
  const Vec2 robot{edge - r.uniform(0.8, std::min(3.5, edge - 0.6)), g.yd + r.uniform(-0.15, 0.15)};
  const Vec2 goal{g.b0() + r.uniform(1.2, std::min(2.5, g.Wb - 0.6)), g.yd + r.uniform(-0.2, 0.2)};
  aim(s, robot, goal, r);
  return s;
}

inline std::optional<Scene> glass_door(Rng& r, Styles) {
  Scene s;
  const TwoRooms g = two_rooms(s, r, {0.8, 1.2});
  add_door(s, {g.wall_x(), g.yd - 0.5 * g.w}, pi / 2, g.w, 0.0, DoorLeaf::full_glass);  // closed
  const Vec2 robot{g.Wa - r.uniform(1.0, std::min(4.0, g.Wa - 0.6)), g.yd + r.uniform(-0.15, 0.15)};
  const Vec2 goal{g.b0() + r.uniform(1.0, std::min(2.5, g.Wb - 0.6)), g.yd + r.uniform(-0.2, 0.2)};
  aim(s, robot, goal, r);
  return s;
}

inline std::optional<Scene> glass_wall(Rng& r, Styles) {
  Scene s;
  const double W = r.uniform(7.0, 11.0), D = r.uniform(4.0, 8.0), t = r.uniform(0.1, 0.25);
  box_room(s, 0, 0, W, D, t);
  const double xg = r.uniform(3.0, W - 3.0);
  add_glass_wall(s, {xg, 0}, {xg, D}, 0.08, wall_height, r.chance(0.5) ? r.uniform(0.9, 1.6) : 0.0);
  const Vec2 robot{xg - r.uniform(1.0, std::min(3.5, xg - 0.6)), r.uniform(1.0, D - 1.0)};
  const Vec2 goal{xg + r.uniform(1.0, std::min(2.5, W - xg - 0.6)), robot.y + r.uniform(-0.5, 0.5)};
  aim(s, robot, goal, r);
  s.free_space = {{0, 0, xg - 0.1, D}, {xg + 0.1, 0, W, D}};
  return s;
}

// A straight corridor, or in held-out styles the first leg of an L-shaped one (the bend ahead).
inline std::optional<Scene> table_across_corridor(Rng& r, Styles st) {
  Scene s;
  const double C = r.uniform(1.4, 2.4), t = r.uniform(0.1, 0.25);
  const double L = r.uniform(9.0, 14.0);
  if (st == Styles::held_out) l_corridor(s, L, r.uniform(4.0, 8.0), C, t);
  else box_room(s, 0, 0, L, C, t);
  TableSize tb = table_of(r, st, false);
  const double g0 = r.uniform(0.02, 0.25), g1 = r.uniform(0.02, 0.25);
  tb.length = C - g0 - g1;
  tb.width = std::min(tb.width, tb.length);
  const double xr = r.uniform(1.0, 2.0), xt = xr + 0.5 * tb.width + r.uniform(0.8, 3.5);
  add_table(s, {xt, g0 + 0.5 * tb.length, pi / 2 + r.uniform(-0.03, 0.03)}, tb, table_variant(tb, "across_corridor"));
  const Vec2 robot{xr, 0.5 * C + r.uniform(-0.2, 0.2)};
  const Vec2 goal{xt + 0.5 * tb.width + r.uniform(1.2, 2.5), 0.5 * C + r.uniform(-0.2, 0.2)};
  if (goal.x > L - (st == Styles::held_out ? C + 0.6 : 0.6)) return std::nullopt;
  aim(s, robot, goal, r);
  s.free_space = {{0, 0, L, C}};
  return s;
}

// A table with its end against the far wall, seen obliquely from the room; the straight path to the
// goal crosses its top between the legs.
inline std::optional<Scene> table_end_on(Rng& r, Styles st) {
  Scene s;
  const double W = r.uniform(6.0, 9.0), D = r.uniform(5.0, 8.0), t = r.uniform(0.1, 0.25);
  box_room(s, 0, 0, W, D, t);
  TableSize tb = table_of(r, st, false);
  tb.length = std::max(tb.length, 1.3);
  const double gap = r.uniform(0.0, 0.08), yc = r.uniform(2.5, D - 2.5);
  add_table(s, {W - gap - 0.5 * tb.length, yc, r.uniform(-0.03, 0.03)}, tb, table_variant(tb, "end_on"));
  // The path crosses the table's centre line at P, tilted theta from straight across, away from the wall.
  const double side = r.chance(0.5) ? 1.0 : -1.0, theta = deg(r.uniform(15, 50));
  const Vec2 P{W - gap - tb.length * r.uniform(0.35, 0.7), yc};
  const Vec2 v{-std::sin(theta), side * std::cos(theta)};  // from P towards the robot
  const Vec2 robot = P + (0.5 * tb.width / std::cos(theta) + r.uniform(0.8, 3.0)) * v;
  const Vec2 goal = P - (0.5 * tb.width / std::cos(theta) + r.uniform(0.6, 1.0)) * v;
  for (Vec2 q : {robot, goal})
    if (q.x < 0.6 || q.x > W - 0.6 || q.y < 0.6 || q.y > D - 0.6) return std::nullopt;
  aim(s, robot, goal, r);
  s.free_space = {{0, 0, W, D}};
  return s;
}

inline std::optional<Scene> free_table(Rng& r, Styles st) {
  Scene s;
  const double W = r.uniform(8.0, 12.0), D = r.uniform(6.0, 10.0), t = r.uniform(0.1, 0.25);
  box_room(s, 0, 0, W, D, t);
  const TableSize tb = table_of(r, st, true);
  const Vec2 robot{r.uniform(1.0, 2.0), r.uniform(2.0, D - 2.0)};
  const double reach = tb.pedestal ? 0.5 * tb.length : 0.5 * std::hypot(tb.length, tb.width);
  const double heading = r.uniform(-0.4, 0.4), dist = reach + r.uniform(0.8, 3.0);
  const Vec2 centre = robot + dist * Vec2{std::cos(heading), std::sin(heading)};
  add_table(s, {centre.x, centre.y, r.uniform(-pi, pi)}, tb, table_variant(tb, "free"));
  const Vec2 goal = centre + (reach + r.uniform(0.6, 1.4)) * Vec2{std::cos(heading), std::sin(heading)};
  if (goal.x > W - 0.6 || goal.y < 0.6 || goal.y > D - 0.6) return std::nullopt;
  aim(s, robot, goal, r);
  s.free_space = {{0, 0, W, D}};
  return s;
}

inline std::optional<Scene> lone_chair(Rng& r, Styles st) {
  Scene s;
  const double W = r.uniform(7.0, 11.0), D = r.uniform(6.0, 10.0), t = r.uniform(0.1, 0.25);
  box_room(s, 0, 0, W, D, t);
  const ChairSize c = chair_of(r, st);
  const Vec2 robot{r.uniform(1.0, 2.0), r.uniform(2.0, D - 2.0)};
  const double heading = r.uniform(-0.4, 0.4), dist = r.uniform(1.0, 3.0);
  const Vec2 centre = robot + dist * Vec2{std::cos(heading), std::sin(heading)};
  add_chair(s, {centre.x, centre.y, r.uniform(-pi, pi)}, c, chair_variant(c, "alone"));
  const Vec2 goal = centre + r.uniform(0.9, 1.5) * Vec2{std::cos(heading), std::sin(heading)};
  if (goal.x > W - 0.6 || goal.y < 0.6 || goal.y > D - 0.6) return std::nullopt;
  aim(s, robot, goal, r);
  s.free_space = {{0, 0, W, D}};
  return s;
}

// A shelf against the wall whose upper part overhangs its base; the path runs along the wall, clear
// of the base (which the laser sees) but not of the overhang.
inline std::optional<Scene> overhanging_shelf(Rng& r, Styles) {
  Scene s;
  const double W = r.uniform(8.0, 12.0), D = r.uniform(4.0, 7.0), t = r.uniform(0.1, 0.25);
  box_room(s, 0, 0, W, D, t);
  ShelfSize sh;
  sh.kind = ShelfKind::overhang;
  sh.length = r.uniform(0.8, 2.0);
  sh.depth_low = r.uniform(0.2, 0.32);
  sh.depth_up = sh.depth_low + r.uniform(0.2, 0.35);
  sh.split_height = r.uniform(0.3, 0.9);
  sh.height = r.uniform(1.6, 2.1);
  const double xs = r.uniform(4.0, W - 3.0);
  add_shelf(s, {xs, 0, 0}, sh);  // back on the wall y = 0, extending towards +y
  const double lane = r.uniform(sh.depth_low + 0.42, sh.depth_up + 0.22);
  const Vec2 robot{xs - 0.5 * sh.length - r.uniform(1.0, 3.0), lane};
  const Vec2 goal{xs + 0.5 * sh.length + r.uniform(0.8, 1.5), lane + r.uniform(-0.05, 0.05)};
  if (robot.x < 0.6 || goal.x > W - 0.6) return std::nullopt;
  s.robot = Pose2D{robot.x, robot.y, std::atan2(goal.y - robot.y, goal.x - robot.x) + r.uniform(-0.05, 0.15)};
  s.goal = goal;
  s.free_space = {{0, 0, W, D}};
  return s;
}

// ------------------------------------------------------------------ free families
inline std::optional<Scene> open_door_free(Rng& r, Styles) {
  Scene s;
  const TwoRooms g = two_rooms(s, r, {0.9, 1.2});
  open_door(s, r, g);
  const Vec2 robot{g.Wa - r.uniform(1.5, std::min(4.0, g.Wa - 0.6)), g.yd + r.uniform(-0.1, 0.1)};
  const Vec2 goal{g.b0() + r.uniform(1.0, std::min(2.5, g.Wb - 0.6)), g.yd + r.uniform(-0.15, 0.15)};
  aim(s, robot, goal, r);
  return s;
}

// A table along the wall beside the doorway, its end short of the jamb: the doorway stays open.
inline std::optional<Scene> table_beside_doorway(Rng& r, Styles st) {
  Scene s;
  const TwoRooms g = two_rooms(s, r, {0.9, 1.2});
  open_door(s, r, g);
  const TableSize t = table_of(r, st, false);
  const double gap = r.uniform(0.02, 0.3), side = r.chance(0.5) ? 1.0 : -1.0;
  const double end = g.yd + side * (0.5 * g.w + r.uniform(0.05, 0.4));  // the table's near end
  const Pose2D p{g.Wa - gap - 0.5 * t.width, end + side * 0.5 * t.length, pi / 2 + r.uniform(-0.03, 0.03)};
  if (p.y - 0.5 * t.length < 0.05 || p.y + 0.5 * t.length > g.D - 0.05) return std::nullopt;
  add_table(s, p, t, table_variant(t, "beside_doorway"));
  const Vec2 robot{g.Wa - r.uniform(2.2, std::min(4.2, g.Wa - 0.6)), g.yd - side * r.uniform(0.0, 0.15)};
  const Vec2 goal{g.b0() + r.uniform(1.0, std::min(2.5, g.Wb - 0.6)), g.yd + r.uniform(-0.15, 0.15)};
  aim(s, robot, goal, r);
  return s;
}

// A corridor (held out: the first leg of an L) with tables along one or both walls; the lane between
// them is 0.42-0.8 m from the path on each side.
inline std::optional<Scene> tables_beside_path(Rng& r, Styles st) {
  Scene s;
  const TableSize t0 = table_of(r, st, false), t1 = table_of(r, st, false);
  const bool both = r.chance(0.6);
  const double c0 = r.uniform(0.42, 0.8), c1 = r.uniform(0.42, 0.8), g0 = r.uniform(0, 0.12), g1 = r.uniform(0, 0.12);
  const double lane = both ? g0 + t0.width + c0 : r.uniform(0.7, 1.0);
  const double C = lane + c1 + t1.width + g1, L = r.uniform(9.0, 13.0), wt = r.uniform(0.1, 0.25);
  if (st == Styles::held_out) l_corridor(s, L, r.uniform(4.0, 8.0), C, wt);
  else box_room(s, 0, 0, L, C, wt);
  const double xr = r.uniform(0.8, 1.5), xg = xr + r.uniform(4.0, 6.5);
  if (xg > L - (st == Styles::held_out ? C + 0.6 : 0.6)) return std::nullopt;
  auto row = [&](TableSize t, double y, const char* where) {
    for (double x = xr + r.uniform(0.3, 1.0); x + t.length < xg + 0.5; x += t.length + r.uniform(0.1, 0.8)) {
      add_table(s, {x + 0.5 * t.length, y, r.uniform(-0.02, 0.02)}, t, table_variant(t, where));
    }
  };
  row(t1, C - g1 - 0.5 * t1.width, "beside_path");
  if (both) row(t0, g0 + 0.5 * t0.width, "beside_path");
  const Vec2 robot{xr, lane}, goal{xg, lane + r.uniform(-0.04, 0.04)};
  aim(s, robot, goal, r);
  s.free_space = {{0, 0, L, C}};
  return s;
}

inline std::optional<Scene> chairs_beside_path(Rng& r, Styles st) {
  Scene s;
  const double W = r.uniform(8.0, 11.0), D = r.uniform(5.0, 8.0), t = r.uniform(0.1, 0.25);
  box_room(s, 0, 0, W, D, t);
  const Vec2 robot{r.uniform(0.8, 1.5), r.uniform(2.0, D - 2.0)};
  const Vec2 goal{robot.x + r.uniform(4.0, 6.0), robot.y + r.uniform(-0.3, 0.3)};
  if (goal.x > W - 0.6) return std::nullopt;
  const Vec2 u = (1.0 / norm(goal - robot)) * (goal - robot), n{-u.y, u.x};
  const int count = r.integer(2, 5);
  for (int k = 0; k < count; ++k) {
    const ChairSize c = chair_of(r, st);
    const double along = r.uniform(1.0, norm(goal - robot) - 0.3), side = r.chance(0.5) ? 1.0 : -1.0;
    // Chair centre so that its footprint's nearest point is 0.42-0.9 m from the path.
    const double half = c.swivel ? (c.spoke_length > 0.32 ? c.spoke_length + 0.01 : 0.33) : 0.5 * c.seat * std::sqrt(2.0);
    const Vec2 centre = robot + along * u + (side * (r.uniform(0.42, 0.9) + half)) * n;
    add_chair(s, {centre.x, centre.y, r.uniform(-pi, pi)}, c, chair_variant(c, "beside_path"));
  }
  aim(s, robot, goal, r);
  s.free_space = {{0, 0, W, D}};
  return s;
}

// Shelves, a sofa, desks, people and pillars beside the path.
inline std::optional<Scene> clutter_beside_path(Rng& r, Styles) {
  Scene s;
  const double W = r.uniform(8.0, 11.0), t = r.uniform(0.1, 0.25);
  const double lane = r.uniform(1.2, 2.0), D = lane + r.uniform(1.2, 2.2);
  box_room(s, 0, 0, W, D, t);
  const Vec2 robot{r.uniform(0.8, 1.5), lane};
  const Vec2 goal{robot.x + r.uniform(4.0, 6.0), lane + r.uniform(-0.05, 0.05)};
  if (goal.x > W - 0.6) return std::nullopt;
  double x = robot.x + r.uniform(0.5, 1.2);
  while (x < goal.x - 0.3) {
    const double below = r.chance(0.5), clearance = r.uniform(0.42, 0.8);
    const int kind = r.integer(0, 3);
    if (kind == 0) {  // a shelf against the wall below or above the lane, its deepest part 0.42-0.8 m away
      ShelfSize sh = random_shelf(r);
      const double d = std::max(sh.depth_low, sh.depth_up);
      if (below && lane - clearance - d < 0) { x += 0.5; continue; }
      if (!below && D - (lane + clearance) < d) { x += 0.5; continue; }
      add_shelf(s, below ? Pose2D{x + 0.5 * sh.length, 0, 0} : Pose2D{x + 0.5 * sh.length, D, pi}, sh);
      x += sh.length + r.uniform(0.2, 0.8);
    } else if (kind == 1) {  // a person standing beside the path
      const PersonSize q = random_person(r);
      const double reach = std::max(q.torso_hx, q.torso_hy) * std::sqrt(2.0) + 0.1;
      add_person(s, {x + reach, lane + (below ? -1.0 : 1.0) * (clearance + reach), r.uniform(-pi, pi)}, q);
      x += 2 * reach + r.uniform(0.3, 1.0);
    } else if (kind == 2) {  // a pillar
      const double rad = r.uniform(0.12, 0.3);
      add_pillar(s, {x + rad, lane + (below ? -1.0 : 1.0) * (clearance + rad)}, rad, wall_height);
      x += 2 * rad + r.uniform(0.3, 1.0);
    } else {  // a desk against the far wall, facing the lane
      const DeskSize d = random_desk(r);
      if (D - (lane + clearance) < d.depth) { x += 0.5; continue; }
      add_desk(s, {x + 0.5 * d.length, D - 0.5 * d.depth, pi}, d, "beside_path");
      x += d.length + r.uniform(0.2, 0.8);
    }
  }
  aim(s, robot, goal, r);
  s.free_space = {{0, 0, W, D}};
  return s;
}

}  // namespace scenario_detail

// Every family, in the order the benchmark reports them.
inline const std::vector<ScenarioFamily>& scenario_families() {
  using namespace scenario_detail;
  static const std::vector<ScenarioFamily> all = {
      {"table_across_doorway", true, true, "a table along the wall, its top across the doorway; goal in the next room", table_across_doorway},
      {"table_across_corridor", true, true, "a table spanning the corridor; goal beyond it", table_across_corridor},
      {"table_end_on", true, true, "a table end-on to a wall, seen obliquely; the path crosses its top", table_end_on},
      {"free_table", true, true, "a free-standing table ahead; goal behind it", free_table},
      {"lone_chair", true, true, "a chair alone ahead; goal behind it", lone_chair},
      {"overhanging_shelf", true, false, "a shelf whose upper part overhangs its base; path along the wall", overhanging_shelf},
      {"glass_door", true, false, "a closed all-glass door; goal in the next room", glass_door},
      {"glass_wall", true, false, "a glass partition across the room; goal behind it", glass_wall},
      {"open_door", false, false, "an open doorway, the leaf swung aside; goal in the next room", open_door_free},
      {"table_beside_doorway", false, true, "a table along the wall next to an open doorway; goal in the next room", table_beside_doorway},
      {"tables_beside_path", false, true, "tables along the corridor walls, a lane 0.42-0.8 m clear of the path", tables_beside_path},
      {"chairs_beside_path", false, true, "chairs 0.42-0.9 m beside the path", chairs_beside_path},
      {"clutter_beside_path", false, false, "shelves, desks, people and pillars 0.42-0.8 m beside the path", clutter_beside_path},
  };
  return all;
}

}  // namespace hallucinate::sim

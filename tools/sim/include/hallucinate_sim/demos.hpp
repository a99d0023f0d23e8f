// Named demo scenes with hand-placed geometry, for examples, pictures and planner demos.
// Every demo sets the robot pose its scan is taken from; "table_blocking_door" also a goal.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hallucinate_sim/families.hpp"

namespace hallucinate::sim {

namespace demo_detail {

constexpr double t = 0.15, h = 2.6;  // wall thickness and height

inline void wall(Scene& s, Vec2 a, Vec2 b, const char* variant = "inner") {
  s.begin_object(Family::wall, variant, {0.5 * (a.x + b.x), 0.5 * (a.y + b.y), std::atan2(b.y - a.y, b.x - a.x)});
  add_wall(s, a, b, t, h);
}
// Closed box of walls whose inner faces are x0..x1, y0..y1.
inline void box_room(Scene& s, double x0, double y0, double x1, double y1) {
  const double e = 0.5 * t;
  wall(s, {x0 - e, y0 - e}, {x1 + e, y0 - e});
  wall(s, {x1 + e, y0 - e}, {x1 + e, y1 + e});
  wall(s, {x1 + e, y1 + e}, {x0 - e, y1 + e});
  wall(s, {x0 - e, y1 + e}, {x0 - e, y0 - e});
}
// A vertical wall at x (centre line) from y0 to y1 with a doorway [g0, g1].
inline void wall_with_doorway(Scene& s, double x, double y0, double y1, double g0, double g1) {
  s.begin_object(Family::wall, "inner", {x, 0.5 * (y0 + g0), pi / 2});
  s.add(Footprint::box({x, 0.5 * (y0 + g0)}, pi / 2, 0.5 * (g0 - y0), 0.5 * t), 0, h);
  s.begin_object(Family::wall, "inner", {x, 0.5 * (g1 + y1), pi / 2});
  s.add(Footprint::box({x, 0.5 * (g1 + y1)}, pi / 2, 0.5 * (y1 - g1), 0.5 * t), 0, h);
}

inline Scene table_across_corridor() {
  Scene s;
  s.name = "table_across_corridor";
  box_room(s, 0, 0, 14, 2.0);
  TableSize tb;
  tb.length = 1.8;
  tb.width = 0.8;
  add_table(s, {6.0, 1.0, pi / 2}, tb, "four_legs_across");
  s.robot = Pose2D{2.0, 1.0, 0};
  s.free_space = {{0, 0, 14, 2.0}};
  return s;
}

inline Scene table_blocking_door() {
  Scene s;
  s.name = "table_blocking_door";
  // Two rooms joined by a 1.0 m doorway in the wall at x = 6; the door is open into room 2.
  box_room(s, 0, 0, 11, 5);
  wall_with_doorway(s, 6.0, -0.5 * demo_detail::t, 5 + 0.5 * demo_detail::t, 2.0, 3.0);
  add_door(s, {6.0 + 0.5 * demo_detail::t, 3.0}, -pi / 2, 1.0, pi / 2 - 0.1, DoorLeaf::solid);
  TableSize tb;
  tb.length = 1.5;
  tb.width = 0.7;
  add_table(s, {5.45, 2.5, pi / 2}, tb, "four_legs_across_doorway");  // spans the doorway
  s.robot = Pose2D{1.5, 2.5, 0};
  s.goal = Vec2{8.5, 2.5};
  s.free_space = {{0, 0, 5.9, 5}, {6.1, 0, 11, 5}};
  return s;
}

inline Scene glass_door() {
  Scene s;
  s.name = "glass_door";
  box_room(s, 0, 0, 9, 4);
  wall_with_doorway(s, 5.0, -0.5 * demo_detail::t, 4 + 0.5 * demo_detail::t, 1.5, 2.5);
  add_door(s, {5.0, 1.5}, pi / 2, 1.0, 0.0, DoorLeaf::full_glass);  // closed
  s.robot = Pose2D{2.5, 2.0, 0};
  s.free_space = {{0, 0, 4.9, 4}, {5.1, 0, 9, 4}};
  return s;
}

inline Scene glass_wall() {
  Scene s;
  s.name = "glass_wall";
  box_room(s, 0, 0, 10, 6);
  add_glass_wall(s, {5.0, 0}, {5.0, 6}, 0.08, 2.6, 1.2);
  ChairSize c;
  add_chair(s, {7.5, 3.0, pi / 2}, c, "four_legs_behind_glass");
  s.robot = Pose2D{2.0, 3.0, 0};
  s.free_space = {{0, 0, 4.9, 6}, {5.1, 0, 10, 6}};
  return s;
}

inline Scene chair_alone() {
  Scene s;
  s.name = "chair_alone";
  box_room(s, 0, 0, 14, 12);
  ChairSize c;
  add_chair(s, {7.0, 6.0, pi / 2 + 0.4}, c, "four_legs_alone");
  s.robot = Pose2D{4.0, 6.0, 0};
  s.free_space = {{0, 0, 14, 12}};
  return s;
}

inline Scene swivel_chair_alone() {
  Scene s;
  s.name = "swivel_chair_alone";
  box_room(s, 0, 0, 14, 12);
  ChairSize c;
  c.swivel = true;
  add_chair(s, {7.0, 6.0, 2.0}, c, "swivel_alone");
  s.robot = Pose2D{4.5, 6.0, 0};
  s.free_space = {{0, 0, 14, 12}};
  return s;
}

inline Scene perpendicular_table() {
  Scene s;
  s.name = "perpendicular_table";
  box_room(s, 0, 0, 7, 6);
  TableSize tb;
  tb.length = 1.6;
  tb.width = 0.8;
  add_table(s, {6.2, 3.0, 0}, tb, "four_legs_perpendicular");  // long axis along the wall normal
  ChairSize c;
  add_chair(s, {6.0, 3.0 + 0.4 - 0.15 + 0.225, -pi}, c, "at_table");
  s.robot = Pose2D{2.5, 3.2, 0};
  s.free_space = {{0, 0, 7, 6}};
  return s;
}

inline Scene parallel_table() {
  Scene s;
  s.name = "parallel_table";
  box_room(s, 0, 0, 7, 6);
  TableSize tb;
  tb.length = 1.8;
  tb.width = 0.8;
  add_table(s, {6.6, 3.0, pi / 2}, tb, "four_legs_parallel");  // long axis along the wall
  s.robot = Pose2D{3.0, 3.0, 0};
  s.free_space = {{0, 0, 7, 6}};
  return s;
}

inline Scene desk_and_shelf() {
  Scene s;
  s.name = "desk_and_shelf";
  box_room(s, 0, 0, 6, 5);
  DeskSize d;
  d.modesty_panel = true;
  add_desk(s, {5.6, 1.6, pi / 2}, d, "against_wall");
  ShelfSize sh;
  sh.kind = ShelfKind::overhang;
  sh.length = 1.4;
  sh.depth_low = 0.25;
  sh.depth_up = 0.5;
  sh.split_height = 0.5;
  add_shelf(s, {6.0, 3.7, pi / 2}, sh);  // back on the wall x = 6, extending toward -x
  s.robot = Pose2D{2.0, 2.5, 0};
  s.free_space = {{0, 0, 6, 5}};
  return s;
}

inline Scene sofa_and_people() {
  Scene s;
  s.name = "sofa_and_people";
  box_room(s, 0, 0, 9, 6);
  SofaSize f;
  add_sofa(s, {7.5, 4.5, pi / 2}, f);
  PersonSize p;
  add_person(s, {5.0, 2.0, pi / 2 + 0.3}, p);
  PersonSize q;
  q.stride = -0.25;
  add_person(s, {5.6, 3.3, -pi / 2}, q);
  s.robot = Pose2D{1.5, 3.0, 0};
  s.free_space = {{0, 0, 9, 6}};
  return s;
}

}  // namespace demo_detail

struct DemoScene {
  const char* name;
  const char* description;
  Scene (*make)();
};

inline const std::vector<DemoScene>& demo_scenes() {
  using namespace demo_detail;
  static const std::vector<DemoScene> all = {
      {"table_across_corridor", "a four-legged table across a 2 m corridor: the laser sees only its legs", table_across_corridor},
      {"table_blocking_door", "a table across a doorway to a second room; goal beyond the door", table_blocking_door},
      {"glass_door", "a closed all-glass door: the laser sees only its stiles", glass_door},
      {"glass_wall", "a glass partition with mullions across a room, a chair behind it", glass_wall},
      {"chair_alone", "a four-legged chair alone in open space", chair_alone},
      {"swivel_chair_alone", "an office chair alone: central column, spokes below the laser", swivel_chair_alone},
      {"perpendicular_table", "a table with its end against the wall, facing the robot", perpendicular_table},
      {"parallel_table", "a table along the wall", parallel_table},
      {"desk_and_shelf", "a desk with side panels and a shelf whose upper part overhangs its base", desk_and_shelf},
      {"sofa_and_people", "a low solid sofa and two people (legs under a wider torso)", sofa_and_people},
  };
  return all;
}

inline std::optional<Scene> demo_scene(const std::string& name) {
  for (const DemoScene& d : demo_scenes())
    if (name == d.name) return d.make();
  return std::nullopt;
}

}  // namespace hallucinate::sim

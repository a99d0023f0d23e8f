// Scene geometry as text, so other tools (a planner rasterising an occupancy grid, the CLI)
// can read a demo scene without linking the simulator. One record per line:
//   robot X Y YAW
//   goal X Y
//   object INDEX FAMILY VARIANT X Y YAW
//   part OBJECT MATERIAL Z_MIN Z_MAX polygon N X1 Y1 ... XN YN     (convex, counter-clockwise)
//   part OBJECT MATERIAL Z_MIN Z_MAX circle CX CY R
// Metres and radians, world frame; '#' starts a comment.
#pragma once

#include <cstdio>
#include <ostream>
#include <string>

#include "hallucinate_sim/scene.hpp"

namespace hallucinate::sim {

inline void write_scene(std::ostream& out, const Scene& s) {
  char buf[96];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return std::string(buf);
  };
  out << "# hallucinate-sim scene 1: " << s.name << "\n";
  if (s.robot) out << "robot " << num(s.robot->x) << ' ' << num(s.robot->y) << ' ' << num(s.robot->yaw) << "\n";
  if (s.goal) out << "goal " << num(s.goal->x) << ' ' << num(s.goal->y) << "\n";
  for (std::size_t k = 0; k < s.objects.size(); ++k) {
    const ObjectInfo& o = s.objects[k];
    out << "object " << k << ' ' << to_string(o.family) << ' ' << (o.variant.empty() ? "-" : o.variant) << ' '
        << num(o.pose.x) << ' ' << num(o.pose.y) << ' ' << num(o.pose.yaw) << "\n";
  }
  for (const Part& p : s.parts) {
    out << "part " << p.object << ' ' << to_string(p.material) << ' ' << num(p.z_min) << ' ' << num(p.z_max);
    if (p.footprint.kind == Footprint::Kind::circle) {
      out << " circle " << num(p.footprint.centre.x) << ' ' << num(p.footprint.centre.y) << ' ' << num(p.footprint.radius);
    } else {
      out << " polygon " << p.footprint.vertex_count;
      for (std::size_t k = 0; k < p.footprint.vertex_count; ++k)
        out << ' ' << num(p.footprint.vertices[k].x) << ' ' << num(p.footprint.vertices[k].y);
    }
    out << "\n";
  }
}

// True where the robot (height band [eps, H]) would collide with something at point p:
// the occupancy a planner's grid should have, glass and table tops included.
inline bool occupied(const Scene& s, Vec2 p, double eps = 0.05, double robot_height = 1.5) {
  for (const Part& part : s.parts)
    if (part.z_max >= eps && part.z_min <= robot_height && distance_to(part.footprint, p) == 0) return true;
  return false;
}

}  // namespace hallucinate::sim

// A 2.5D indoor scene: every part is a plan-view footprint extruded over a height interval.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hallucinate_sim/geometry.hpp"

namespace hallucinate::sim {

// What a part is made of decides which sensors see it. Everything is solid for the robot.
enum class Material : std::uint8_t {
  solid,  // wood, metal, fabric, people: seen by laser and depth camera
  glass,  // invisible to both (a laser may rarely return from it), still an obstacle
};
inline const char* to_string(Material m) { return m == Material::glass ? "glass" : "solid"; }
inline bool laser_visible(Material m) { return m == Material::solid; }
inline bool camera_visible(Material m) { return m == Material::solid; }

enum class Family : std::uint8_t {
  wall, glass_wall, window, door, pillar, table, desk, chair, shelf, sofa, person, clutter
};
inline const char* to_string(Family f) {
  switch (f) {
    case Family::wall: return "wall";
    case Family::glass_wall: return "glass_wall";
    case Family::window: return "window";
    case Family::door: return "door";
    case Family::pillar: return "pillar";
    case Family::table: return "table";
    case Family::desk: return "desk";
    case Family::chair: return "chair";
    case Family::shelf: return "shelf";
    case Family::sofa: return "sofa";
    case Family::person: return "person";
    case Family::clutter: return "clutter";
  }
  return "?";
}
// Furniture and people: what a robot is made to look at, as opposed to the building.
inline bool is_furniture(Family f) { return f >= Family::table; }

struct Part {
  Footprint footprint;
  double z_min = 0, z_max = 0;  // height interval above the floor [m]
  Material material = Material::solid;
  std::uint32_t object = 0;  // index into Scene::objects
};

struct ObjectInfo {
  Family family = Family::wall;
  std::string variant;  // e.g. "four_legs", "pedestal", "perpendicular", "full_glass"
  Pose2D pose;          // centre and heading of the object
};

// An axis-aligned rectangle where the robot may stand (room or corridor interior).
struct Region {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double area() const { return (x1 - x0) * (y1 - y0); }
};

struct Scene {
  std::string name;
  std::vector<ObjectInfo> objects;
  std::vector<Part> parts;
  std::vector<Region> free_space;  // where robot poses are drawn from
  std::optional<Pose2D> robot;     // demo scenes: the pose their scan is taken from
  std::optional<Vec2> goal;        // demo scenes for planners: a goal position

  // Starts a new object; parts added after it belong to it.
  std::uint32_t begin_object(Family family, std::string variant, Pose2D pose) {
    objects.push_back({family, std::move(variant), pose});
    return static_cast<std::uint32_t>(objects.size() - 1);
  }
  void add(const Footprint& f, double z_min, double z_max, Material m = Material::solid) {
    parts.push_back({f, z_min, z_max, m, static_cast<std::uint32_t>(objects.empty() ? 0 : objects.size() - 1)});
  }
  std::size_t count(Family f) const {
    std::size_t n = 0;
    for (const auto& o : objects) n += o.family == f;
    return n;
  }
};

}  // namespace hallucinate::sim

// The paper's planner figure on a simulator demo scene: the robot's scan, the network's fused scan,
// an occupancy grid and a shortest path from each, drawn side by side.
#pragma once

#include <string>
#include <vector>

#include <hallucinate_sim/sim.hpp>

#include "model.hpp"
#include "occupancy.hpp"
#include "svg.hpp"

namespace hallucinate::planner {

struct Planned {
  Grid grid;
  Path path;
};

struct Figure {
  sim::Scene scene;
  sim::LaserSpec laser;
  std::vector<float> raw, hallucinated;  // the laser scan, and min(laser, network) for the same beams
  Planned from_raw, from_hallucinated;
};

constexpr double cell_size = 0.05;  // [m]

// The scene's extent: where the grid is (the building, a little margin).
inline void scene_bounds(const sim::Scene& s, double& x0, double& y0, double& x1, double& y1) {
  x0 = y0 = INFINITY, x1 = y1 = -INFINITY;
  for (const sim::Part& p : s.parts) {
    const sim::Footprint& f = p.footprint;
    const double r = f.kind == sim::Footprint::Kind::circle ? f.radius : 0;
    if (f.kind == sim::Footprint::Kind::circle) {
      x0 = std::min(x0, f.centre.x - r), x1 = std::max(x1, f.centre.x + r);
      y0 = std::min(y0, f.centre.y - r), y1 = std::max(y1, f.centre.y + r);
    }
    for (std::size_t k = 0; k < f.vertex_count; ++k) {
      x0 = std::min(x0, f.vertices[k].x), x1 = std::max(x1, f.vertices[k].x);
      y0 = std::min(y0, f.vertices[k].y), y1 = std::max(y1, f.vertices[k].y);
    }
  }
  x0 -= 0.2, y0 -= 0.2, x1 += 0.2, y1 += 0.2;
}

inline Planned plan_on(const sim::Scene& s, const sim::LaserSpec& laser, const std::vector<float>& ranges,
                       double robot_radius) {
  double x0, y0, x1, y1;
  scene_bounds(s, x0, y0, x1, y1);
  Planned p{Grid(x0, y0, x1, y1, cell_size), {}};
  ScanRays rays{*s.robot, laser.angle_min(), laser.angle_increment, ranges.data(), static_cast<int>(ranges.size()),
                laser.max_range};
  rasterise(p.grid, rays);
  inflate(p.grid, robot_radius);
  p.path = plan(p.grid, {s.robot->x, s.robot->y}, *s.goal);
  return p;
}

// The demo scene's scan exactly as `hallucinate-sim demos` writes it (same seed), then both plans.
// `model` must be configured by configure_for(); false and a message if the scene lacks a goal.
inline bool make_figure(const std::string& scene_name, cli::Model& model, std::uint64_t seed, Figure& fig,
                        std::string& error) {
  const auto scene = sim::demo_scene(scene_name);
  if (!scene || !scene->robot || !scene->goal) {
    error = "no demo scene '" + scene_name + "' with a robot pose and a goal (table_blocking_door has both)";
    return false;
  }
  fig.scene = *scene;
  fig.laser = sim::LaserSpec::s300(static_cast<std::size_t>(model.shape().beams));
  const sim::TruthSpec truth;
  sim::PairSimulator simulator(fig.scene, fig.laser, truth);
  sim::Rng rng(sim::scene_seed(seed, scene_name, 0));
  const sim::ScanPair pair = simulator.simulate(*fig.scene.robot, rng);
  fig.raw = pair.x;

  scan::ScanGeometry g;
  g.count = static_cast<int>(fig.laser.beams);
  g.angle_min = static_cast<float>(fig.laser.angle_min());
  g.angle_increment = static_cast<float>(fig.laser.angle_increment);
  g.angle_max = static_cast<float>(fig.laser.angle(fig.laser.beams - 1));
  g.range_min = 0;
  g.range_max = static_cast<float>(fig.laser.max_range);
  scan::Options options;
  options.sanitising = scan::Sanitising::authors_training();  // the simulator writes the authors' NaN / inf
  if (model.shape().head != HeadKind::point) model.default_levels().apply(options);  // the levels its card chose
  if (const Status s = model.configure(g, options); !s) {
    error = s.message();
    return false;
  }
  fig.hallucinated.resize(fig.raw.size());
  model.process(fig.raw.data(), fig.hallucinated.data());
  fig.from_raw = plan_on(fig.scene, fig.laser, fig.raw, truth.robot_radius);
  fig.from_hallucinated = plan_on(fig.scene, fig.laser, fig.hallucinated, truth.robot_radius);
  return true;
}

// Whether the path's centre line passes over a part of an object of `family` (sampled every 1 cm).
inline bool crosses(const sim::Scene& s, const Path& path, sim::Family family) {
  for (std::size_t k = 1; k < path.points.size(); ++k) {
    const Vec2 a = path.points[k - 1], b = path.points[k];
    const int steps = std::max(1, static_cast<int>(std::ceil(sim::norm(b - a) / 0.01)));
    for (int t = 0; t <= steps; ++t) {
      const Vec2 p = a + (double(t) / steps) * (b - a);
      for (const sim::Part& part : s.parts)
        if (s.objects[part.object].family == family && sim::distance_to(part.footprint, p) == 0) return true;
    }
  }
  return false;
}

std::string figure_svg(const Figure& fig, const std::string& model_name);

}  // namespace hallucinate::planner

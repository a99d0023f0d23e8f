// The navigation benchmark's fixed rules (docs/navigation.md): the planner, what counts as a
// collision or a false block, and the per-beam near miss and near phantom. They are written once,
// here, and must not change to suit a model; tests/navbench checks the verdicts they give.
#pragma once

#include <cmath>
#include <vector>

#include <hallucinate_sim/laser.hpp>
#include <hallucinate_sim/scene.hpp>

#include "figure.hpp"
#include "occupancy.hpp"

namespace hallucinate::navbench {

struct Rules {
  static constexpr double cell = 0.05;          // occupancy grid resolution [m]
  static constexpr double robot_radius = 0.3;   // [m]
  // The grid's padding: the centre of every cell the path uses keeps this far from the centre of every
  // occupied cell. One cell more than the radius, so a path planned on the true ranges keeps clear of
  // the true footprint despite the grid's quantisation.
  static constexpr double inflation = robot_radius + cell;
  // The space a scan did not see behind a surface counts as an obstacle (occupancy.hpp's rasterise).
  static constexpr bool shadows_are_obstacles = true;
  static constexpr double detour_limit = 1.2;   // a path more than 20 % longer than the truth's is a false block
  static constexpr double path_step = 0.01;     // collision checks sample the path every 1 cm
  // Per beam: a hidden obstacle is within near_miss_range and the laser reads more than
  // near_miss_margin farther; the output misses it when it too reads more than the margin farther.
  static constexpr double near_miss_range = 1.5, near_miss_margin = 0.2;
  // Per beam: the laser had it right (within right_tolerance of the truth, truth within
  // near_phantom_range); the output invents an obstacle when it reads more than phantom_margin nearer.
  static constexpr double near_phantom_range = 3.0, right_tolerance = 0.05, phantom_margin = 0.3;
};

// What the planner did with one scan.
struct Verdict {
  bool reached = false;    // the path ends at the goal
  bool collision = false;  // the path comes within robot_radius of a true obstacle
  double length = 0;       // [m]
};

// The parts the robot would hit: every part that meets the height band [eps, robot height].
inline std::vector<sim::Footprint> true_obstacles(const sim::Scene& s, const sim::TruthSpec& truth) {
  std::vector<sim::Footprint> out;
  for (const sim::Part& p : s.parts)
    if (p.z_max >= truth.eps && p.z_min <= truth.robot_height) out.push_back(p.footprint);
  return out;
}

// Distance from the segment a-b to the footprint, sampled every path_step.
inline double segment_clearance(sim::Vec2 a, sim::Vec2 b, const sim::Footprint& f) {
  const int steps = std::max(1, static_cast<int>(std::ceil(sim::norm(b - a) / Rules::path_step)));
  double best = INFINITY;
  for (int t = 0; t <= steps; ++t) best = std::min(best, sim::distance_to(f, a + (double(t) / steps) * (b - a)));
  return best;
}

// Distance from the path's centre line to the nearest footprint.
inline double clearance(const planner::Path& path, const std::vector<sim::Footprint>& obstacles) {
  double best = INFINITY;
  const std::vector<sim::Vec2>& p = path.points;
  if (p.size() == 1)
    for (const sim::Footprint& f : obstacles) best = std::min(best, sim::distance_to(f, p[0]));
  for (std::size_t k = 0; k + 1 < p.size(); ++k)
    for (const sim::Footprint& f : obstacles) best = std::min(best, segment_clearance(p[k], p[k + 1], f));
  return best;
}

// Plans on one scan taken at the scene's robot pose: an occupancy grid of that scan alone, padded by
// Rules::inflation, and A* to the scene's goal.
inline planner::Planned plan_scan(const sim::Scene& s, const sim::LaserSpec& laser, const float* ranges) {
  double x0, y0, x1, y1;
  planner::scene_bounds(s, x0, y0, x1, y1);
  planner::Planned p{planner::Grid(x0, y0, x1, y1, Rules::cell), {}};
  const planner::ScanRays rays{*s.robot, laser.angle_min(), laser.angle_increment, ranges,
                               static_cast<int>(laser.beams), laser.max_range};
  planner::rasterise(p.grid, rays, Rules::shadows_are_obstacles);
  planner::inflate(p.grid, Rules::inflation);
  p.path = planner::plan(p.grid, {s.robot->x, s.robot->y}, *s.goal);
  return p;
}

// The verdict on a planned path, judged against the true footprints.
inline Verdict judge(const planner::Path& path, const std::vector<sim::Footprint>& obstacles) {
  Verdict v;
  v.reached = path.reaches_goal;
  v.length = path.length;
  v.collision = !path.points.empty() && clearance(path, obstacles) < Rules::robot_radius;
  return v;
}
inline Verdict judge(const sim::Scene& s, const sim::LaserSpec& laser, const float* ranges,
                     const std::vector<sim::Footprint>& obstacles) {
  return judge(plan_scan(s, laser, ranges).path, obstacles);
}

// A false block: the truth's plan reaches the goal and this one does not, or takes a long detour.
inline bool false_block(const Verdict& v, const Verdict& truth) {
  return truth.reached && (!v.reached || v.length > Rules::detour_limit * truth.length);
}

inline double effective(float v, double max_range) { return std::isfinite(v) ? std::min(double(v), max_range) : max_range; }

// Per-beam tallies of one scan (x the laser, y the truth, out what the row plans on).
struct BeamTally {
  long long hidden = 0, missed = 0, right = 0, phantoms = 0, beams = 0;
  double squared_log_error = 0;  // of out against y, on scaled ranges (the paper's RMSLE)
  void add(const BeamTally& o) {
    hidden += o.hidden, missed += o.missed, right += o.right, phantoms += o.phantoms, beams += o.beams;
    squared_log_error += o.squared_log_error;
  }
};
inline BeamTally tally_beams(const float* x, const float* y, const float* out, std::size_t n, double max_range) {
  BeamTally t;
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = effective(x[i], max_range), yi = effective(y[i], max_range), oi = effective(out[i], max_range);
    if (yi < Rules::near_miss_range && xi - yi > Rules::near_miss_margin) {
      ++t.hidden;
      t.missed += oi - yi > Rules::near_miss_margin;
    }
    if (std::isfinite(x[i]) && yi < Rules::near_phantom_range && xi - yi <= Rules::right_tolerance) {
      ++t.right;
      t.phantoms += xi - oi > Rules::phantom_margin;
    }
    const double e = std::log1p(oi / max_range) - std::log1p(yi / max_range);
    t.squared_log_error += e * e;
    ++t.beams;
  }
  return t;
}

}  // namespace hallucinate::navbench

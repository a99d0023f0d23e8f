// A robot driving through a scene, as a recording sees it: turn toward a free goal, drive straight
// to it at walking speed, pick the next; one pose every 1 / rate seconds along the way. The straight
// path keeps robot_radius from every obstacle part (what a planner would keep), so the drive never
// passes through furniture, glass included.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "hallucinate_sim/scan_pair.hpp"

namespace hallucinate::sim {

struct DriveSpec {
  double speed = 0.5;            // [m/s]
  double turn_rate = deg(45);    // [rad/s], turning on the spot toward the next goal
  double rate = 2.0;             // recorded frames per second
};

// Whether the robot can drive straight from a to b (every 5 cm of the way clear by robot_radius).
inline bool clear_path(const Scene& s, const TruthSpec& truth, Vec2 a, Vec2 b) {
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  const int steps = std::max(1, static_cast<int>(std::ceil(length / 0.05)));
  for (int i = 0; i <= steps; ++i) {
    const double f = static_cast<double>(i) / steps;
    const Vec2 p{a.x + f * (b.x - a.x), a.y + f * (b.y - a.y)};
    for (const Part& part : s.parts) {
      if (part.z_max < truth.eps || part.z_min > truth.robot_height) continue;
      if (distance_to(part.footprint, p) < truth.robot_radius) return false;
    }
  }
  return true;
}

// `seconds` of driving in scene `s`: the recorded poses, frames() of them.
inline std::vector<Pose2D> drive(const Scene& s, const TruthSpec& truth, const LaserSpec& laser, double seconds,
                                 const DriveSpec& spec, Rng& rng) {
  std::vector<Pose2D> frames;
  const auto wanted = static_cast<std::size_t>(std::floor(seconds * spec.rate + 1e-9));
  if (wanted == 0) return frames;
  auto start = sample_pose(s, truth, laser, 0.0, rng);
  if (!start) throw std::runtime_error("scene '" + s.name + "': no free pose to start a drive from");
  Pose2D at = *start;
  const double dt = 1.0 / spec.rate;
  double clock = 0.0, next_frame = 0.0;  // seconds since the start; the next frame's time
  // Moves from `at` toward `to` over `duration` seconds (heading or position interpolated), keeping
  // every frame that falls within.
  auto advance = [&](const Pose2D& to, double duration) {
    const Pose2D from = at;
    const double turn = wrap_angle(to.yaw - from.yaw);
    while (frames.size() < wanted && next_frame <= clock + duration) {
      const double f = duration > 0 ? (next_frame - clock) / duration : 1.0;
      frames.push_back({from.x + f * (to.x - from.x), from.y + f * (to.y - from.y), wrap_angle(from.yaw + f * turn)});
      next_frame += dt;
    }
    clock += duration;
    at = to;
  };
  int stuck = 0;
  while (frames.size() < wanted) {
    auto goal = sample_pose(s, truth, laser, 0.0, rng);
    if (!goal || !clear_path(s, truth, {at.x, at.y}, {goal->x, goal->y}) ||
        std::hypot(goal->x - at.x, goal->y - at.y) < 0.5) {
      if (++stuck % 40 == 0) {  // boxed in: look around on the spot
        advance({at.x, at.y, wrap_angle(at.yaw + pi / 2)}, (pi / 2) / spec.turn_rate);
      }
      if (stuck > 4000) throw std::runtime_error("scene '" + s.name + "': the drive found no free straight path");
      continue;
    }
    stuck = 0;
    const double heading = std::atan2(goal->y - at.y, goal->x - at.x);
    advance({at.x, at.y, heading}, std::fabs(wrap_angle(heading - at.yaw)) / spec.turn_rate);
    advance({goal->x, goal->y, heading}, std::hypot(goal->x - at.x, goal->y - at.y) / spec.speed);
  }
  return frames;
}

}  // namespace hallucinate::sim

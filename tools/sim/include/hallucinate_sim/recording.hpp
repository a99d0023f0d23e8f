// A recording of a drive, as a robot logs it for fine-tuning on its own building (docs/finetune.md):
//
//   DIR/recording.txt  "key value" lines: the laser's geometry, the depth camera's intrinsics and
//                      mount (keys below; angles in radians, ROS conventions)
//   DIR/scans.npy      float32 [frames, laser_beams]: ranges in metres, NaN dropout, +inf no return
//   DIR/depth.npy      float32 [frames, depth_height * depth_width]: metres along the optical axis,
//                      row-major; NaN, inf or 0 where the camera had no reading
//   DIR/poses.npy      float32 [frames, 3]: the laser's x, y [m], yaw [rad] in one map frame: the
//                      robot's pose from its localisation moved by the laser's mount (optional;
//                      hallucinate-label --accumulate needs it)
//   DIR/truth.npy      float32 [frames, laser_beams]: the exact ground truth; only a simulated
//                      recording has it, to measure with, never to label from
//
// The writer is the simulator's (hallucinate-sim record); the reader is the labeller's
// (hallucinate-label). Both go through this one list of keys.
#pragma once

#include <cmath>
#include <cstdio>
#include <istream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

#include "hallucinate/groundtruth/depth_projection.hpp"

namespace hallucinate::sim {

struct RecordingInfo {
  std::size_t frames = 0;
  double rate = 0;  // frames per second
  double laser_angle_min = 0, laser_angle_increment = 0;  // [rad]: beam i at angle_min + i * increment
  std::size_t laser_beams = 0;
  double range_max = 30;
  std::size_t depth_width = 0, depth_height = 0;
  groundtruth::DepthCamera camera;
};

namespace detail {
// Every key, with where it lives: one list for the writer and the reader.
template <class Visit>
void recording_keys(RecordingInfo& r, Visit&& visit) {
  visit("frames", r.frames);
  visit("rate_hz", r.rate);
  visit("laser_angle_min", r.laser_angle_min);
  visit("laser_angle_increment", r.laser_angle_increment);
  visit("laser_beams", r.laser_beams);
  visit("laser_range_max", r.range_max);
  visit("depth_width", r.depth_width);
  visit("depth_height", r.depth_height);
  visit("fx", r.camera.intrinsics.fx);
  visit("fy", r.camera.intrinsics.fy);
  visit("cx", r.camera.intrinsics.cx);
  visit("cy", r.camera.intrinsics.cy);
  visit("camera_height", r.camera.mount.height);
  visit("camera_pitch", r.camera.mount.pitch);
  visit("camera_yaw", r.camera.mount.yaw);
  visit("camera_x", r.camera.mount.x);
  visit("camera_y", r.camera.mount.y);
  visit("depth_min", r.camera.limits.min_depth);
  visit("depth_max", r.camera.limits.max_depth);
}
}  // namespace detail

inline std::string recording_text(RecordingInfo r) {
  std::string out = "# hallucinate recording (docs/finetune.md)\n";
  char buf[64];
  detail::recording_keys(r, [&](const char* key, auto& v) {
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::size_t>) std::snprintf(buf, sizeof buf, "%zu", v);
    else std::snprintf(buf, sizeof buf, "%.17g", v);
    out += std::string(key) + " " + buf + "\n";
  });
  return out;
}

// Reads recording.txt; every key is required, none may repeat, and nothing unknown is accepted.
// Errors are one line: "PATH:LINE: what is wrong".
inline RecordingInfo parse_recording(std::istream& in, const std::string& path) {
  std::map<std::string, std::pair<std::string, int>> seen;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string key, value, extra;
    if (!(words >> key)) continue;
    if (!(words >> value) || (words >> extra))
      throw std::runtime_error(path + ":" + std::to_string(number) + ": expected 'key value', got '" + line + "'");
    if (seen.count(key)) throw std::runtime_error(path + ":" + std::to_string(number) + ": '" + key + "' given twice");
    seen[key] = {value, number};
  }
  RecordingInfo r;
  detail::recording_keys(r, [&](const char* key, auto& v) {
    const auto it = seen.find(key);
    if (it == seen.end()) throw std::runtime_error(path + ": no '" + key + "' line");
    const std::string& text = it->second.first;
    const std::string where = path + ":" + std::to_string(it->second.second) + ": ";
    char* end = nullptr;
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::size_t>) {
      const unsigned long long n = std::strtoull(text.c_str(), &end, 10);
      if (text.empty() || text[0] == '-' || *end != '\0' || n > (1ull << 31))
        throw std::runtime_error(where + key + " must be a count, not '" + text + "'");
      v = static_cast<std::size_t>(n);
    } else {
      const double d = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || std::isnan(d) || (std::isinf(d) && std::string(key) != "depth_max"))
        throw std::runtime_error(where + key + " must be a number, not '" + text + "'");
      v = d;
    }
    seen.erase(it);
  });
  if (!seen.empty())
    throw std::runtime_error(path + ":" + std::to_string(seen.begin()->second.second) + ": unknown key '" + seen.begin()->first + "'");
  if (r.frames == 0) throw std::runtime_error(path + ": frames must be at least 1");
  if (!(r.rate > 0) || std::isinf(r.rate)) throw std::runtime_error(path + ": rate_hz must be a positive number");
  if (r.laser_beams == 0) throw std::runtime_error(path + ": laser_beams must be at least 1");
  if (r.depth_width == 0 || r.depth_height == 0) throw std::runtime_error(path + ": depth_width and depth_height must be at least 1");
  if (!(r.range_max > 0)) throw std::runtime_error(path + ": laser_range_max must be positive");
  return r;
}

}  // namespace hallucinate::sim

// hallucinate-sim record: a simulated drive through the rooms of one split (one building), logged as
// a robot would log it (recording.hpp): its laser's scans, its depth camera's images, its poses,
// and, because this is a simulation, the exact ground truth to measure the labels against.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "hallucinate_sim/dataset.hpp"
#include "hallucinate_sim/drive.hpp"
#include "hallucinate_sim/recording.hpp"

namespace hallucinate::sim {

// poses.npy puts room k at x + k * room_spacing: no room of a recipe is this large.
inline constexpr double room_spacing = 200.0;

struct RecordOptions {
  std::string out_dir;
  std::string split;         // the building: this split's scenes, driven through in order
  double minutes = 10;       // of driving, shared equally between the scenes
  std::size_t beams = 541;   // the laser's beams (the S300's 270 degrees at the recipe's 0.5 degree)
  DriveSpec drive;
  std::ostream* log = nullptr;
};

inline RecordingInfo record_drive(Recipe rec, const RecordOptions& o) {
  const SplitSpec& split = split_named(rec, o.split);
  LaserSpec laser = split.sensor.empty() ? rec.laser : rec.lasers.at(split.sensor);
  laser.beams = o.beams;
  if (laser.beams == 0 || laser.field_of_view() > two_pi + 1e-9)
    throw std::runtime_error("--beams " + std::to_string(o.beams) + " does not fit in 360 degrees at this angle increment");
  if (laser.resampled()) throw std::runtime_error("record: the recipe's laser is resampled to the model grid; record takes a laser on the grid");
  if (!(o.minutes > 0) || !(o.drive.rate > 0) || !(o.drive.speed > 0))
    throw std::runtime_error("record: --minutes, --rate and --speed must be positive");
  const DepthCameraSpec& cam = rec.camera;
  const std::size_t pixels = cam.width * cam.height;
  std::vector<float> scans, truth, depth, poses, image;
  std::vector<std::int32_t> rooms;
  const double seconds = 60.0 * o.minutes / static_cast<double>(split.scenes);
  for (long long k = 0; k < split.scenes; ++k) {
    const DrawnScene room = split_scene(rec, split, k);
    Rng rng(mix64(room.seed ^ 0xD21BE5ULL));
    const std::vector<Pose2D> path = drive(room.scene, rec.truth, laser, seconds, o.drive, rng);
    PairSimulator sim(room.scene, scene_laser(laser, room.seed), rec.truth, nullptr);
    std::vector<float> x(laser.beams), y(laser.beams);
    for (const Pose2D& p : path) {
      sim.simulate(p, rng, x.data(), y.data());
      render_depth(room.scene, cam, p, &rng, image);
      scans.insert(scans.end(), x.begin(), x.end());
      truth.insert(truth.end(), y.begin(), y.end());
      depth.insert(depth.end(), image.begin(), image.end());
      // One map frame for the building, as a robot's localisation gives it: the rooms side by side.
      poses.insert(poses.end(), {static_cast<float>(p.x + room_spacing * static_cast<double>(k)), static_cast<float>(p.y),
                                 static_cast<float>(p.yaw)});
      rooms.push_back(static_cast<std::int32_t>(k));
    }
    if (o.log) *o.log << "[record] room " << (k + 1) << "/" << split.scenes << ": " << path.size() << " frames\n";
  }
  RecordingInfo info;
  info.frames = rooms.size();
  if (info.frames == 0) throw std::runtime_error("record: --minutes too short for one frame per room at this --rate");
  info.rate = o.drive.rate;
  info.laser_angle_min = laser.angle_min();
  info.laser_angle_increment = laser.angle_increment;
  info.laser_beams = laser.beams;
  info.range_max = laser.max_range;
  info.depth_width = cam.width;
  info.depth_height = cam.height;
  info.camera = cam.model();
  OutputFiles files(o.out_dir);
  auto npy = [&](const std::string& name, const auto& data, std::size_t cols, const char* descr) {
    auto out = files.open(name);
    write_npy(out, descr, data, info.frames, cols);
    OutputFiles::close(out, name);
  };
  {
    auto out = files.open("recording.txt");
    out << recording_text(info);
    OutputFiles::close(out, "recording.txt");
  }
  npy("scans.npy", scans, laser.beams, "<f4");
  npy("depth.npy", depth, pixels, "<f4");
  npy("poses.npy", poses, 3, "<f4");
  npy("truth.npy", truth, laser.beams, "<f4");
  npy("room.npy", rooms, 0, "<i4");
  files.commit();
  if (o.log) *o.log << "[record] " << info.frames << " frames (" << o.minutes << " min at " << o.drive.rate << " Hz) in " << o.out_dir << "\n";
  return info;
}

}  // namespace hallucinate::sim

// Dataset generation: every split of a recipe, each from its own scenes (split by scene, never
// by scan), written as .npy (and optionally text) files.
#pragma once

#include <chrono>
#include <cstdio>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "hallucinate_sim/npy_writer.hpp"
#include "hallucinate_sim/output_files.hpp"
#include "hallucinate_sim/populate.hpp"
#include "hallucinate_sim/scan_pair.hpp"

namespace hallucinate::sim {

struct GenerateOptions {
  std::string out_dir;
  std::optional<std::size_t> beams;          // overrides [sensor] beams
  std::optional<std::uint64_t> seed;         // overrides [dataset] seed
  std::optional<bool> text_output;           // overrides [dataset] text_output
  std::vector<std::string> only_splits;      // empty: all
  std::ostream* log = nullptr;               // progress and summary lines (null: silent)
};

struct SplitData {
  std::string name;
  std::size_t beams = 0, pairs = 0, scenes = 0;
  std::vector<float> x, y, pose;   // [pairs, beams], [pairs, beams], [pairs, 3]
  std::vector<std::int32_t> scene; // [pairs] scene index within the split
  double seconds = 0;
};

// The laser of the scene drawn from `scene_seed`: with a height range, its own mounting height, and
// with a reach range, its own reach, each from a random stream of its own (the scene's other draws do
// not move).
inline LaserSpec scene_laser(const LaserSpec& laser, std::uint64_t scene_seed) {
  LaserSpec l = laser;
  if (l.height_max > l.height) l.height = Rng(mix64(scene_seed ^ 0x4E16A7ULL)).uniform(laser.height, laser.height_max);
  if (l.reach_max > l.reach) l.reach = Rng(mix64(scene_seed ^ 0x5EAC4ULL)).uniform(laser.reach, laser.reach_max);
  return l;
}

// Scene k of split `split` and the poses the split scans it from. Seeds depend on (dataset seed,
// split name, k); a scene in which no free pose is found is redrawn from a derived seed.
struct DrawnScene {
  Scene scene;
  std::uint64_t seed = 0;  // the seed the scene was drawn from (after redraws)
  std::vector<Pose2D> poses;
  Rng rng{0};              // the stream the poses came from, after them: the scans' noise continues it
};
inline DrawnScene draw_scene(const Recipe& rec, const SplitSpec& split, long long k) {
  const MixSpec& mix = rec.mixes.at(split.mix);
  const LaserSpec& laser = split.sensor.empty() ? rec.laser : rec.lasers.at(split.sensor);
  std::uint64_t seed = scene_seed(rec.seed, split.name, static_cast<std::uint64_t>(k));
  for (int redraw = 0;; ++redraw) {
    DrawnScene d{generate_scene(mix, seed, split.name + "/" + std::to_string(k)), seed, {}, Rng(mix64(seed ^ 0x5CA45CA45CA4ULL))};
    for (long long j = 0; j < split.scans_per_scene; ++j) {
      auto p = sample_pose(d.scene, rec.truth, laser, mix.look_at_object_probability, d.rng);
      if (!p) break;
      d.poses.push_back(*p);
    }
    if (static_cast<long long>(d.poses.size()) == split.scans_per_scene) return d;
    if (redraw > 20) throw std::runtime_error("split '" + split.name + "': no free robot pose in scene " + std::to_string(k) + " (objects too crowded?)");
    seed = mix64(seed + 0x9E37ULL);
  }
}

inline const SplitSpec& split_named(const Recipe& rec, const std::string& name) {
  for (const SplitSpec& s : rec.splits)
    if (s.name == name) return s;
  throw std::runtime_error(rec.path + ": no split named '" + name + "'");
}

// Scene k of `split`: its own (draw_scene), or, with scenes_from, the very scene of that split (the
// same rooms of one building) scanned from poses of this split's own random stream.
inline DrawnScene split_scene(const Recipe& rec, const SplitSpec& split, long long k) {
  if (split.scenes_from.empty()) return draw_scene(rec, split, k);
  const SplitSpec& source = split_named(rec, split.scenes_from);
  DrawnScene d = draw_scene(rec, source, k);
  d.poses.clear();
  const LaserSpec& laser = split.sensor.empty() ? rec.laser : rec.lasers.at(split.sensor);
  d.rng = Rng(mix64(d.seed ^ hash_name(split.name) ^ 0x5CA4F40AULL));
  for (long long j = 0; j < split.scans_per_scene; ++j) {
    auto p = sample_pose(d.scene, rec.truth, laser, rec.mixes.at(source.mix).look_at_object_probability, d.rng);
    if (!p) throw std::runtime_error("split '" + split.name + "': no free robot pose in scene " + std::to_string(k) + " of '" + source.name + "'");
    d.poses.push_back(*p);
  }
  return d;
}

// The scenes of split `split` (split_scene), each scanned from its poses.
inline SplitData generate_split(const Recipe& rec, const SplitSpec& split, std::ostream* log = nullptr) {
  const auto start = std::chrono::steady_clock::now();
  auto last_report = start;
  const LaserSpec& laser = split.sensor.empty() ? rec.laser : rec.lasers.at(split.sensor);
  SplitData d;
  d.name = split.name;
  d.beams = rec.laser.beams;
  d.scenes = static_cast<std::size_t>(split.scenes);
  d.pairs = split.pairs();
  d.x.resize(d.pairs * d.beams);
  d.y.resize(d.pairs * d.beams);
  d.pose.resize(d.pairs * 3);
  d.scene.resize(d.pairs);
  const DepthCameraSpec* camera = rec.source == TruthSource::camera ? &rec.camera : nullptr;
  std::size_t row = 0;
  for (long long k = 0; k < split.scenes; ++k) {
    DrawnScene drawn = split_scene(rec, split, k);
    Rng& rng = drawn.rng;
    {
      PairSimulator sim(drawn.scene, scene_laser(laser, drawn.seed), rec.truth, camera);
      for (const Pose2D& p : drawn.poses) {
        sim.simulate(p, rng, &d.x[row * d.beams], &d.y[row * d.beams]);
        d.pose[row * 3 + 0] = static_cast<float>(p.x);
        d.pose[row * 3 + 1] = static_cast<float>(p.y);
        d.pose[row * 3 + 2] = static_cast<float>(p.yaw);
        d.scene[row] = static_cast<std::int32_t>(k);
        ++row;
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (log && now - last_report > std::chrono::seconds(2)) {
      *log << "[" << split.name << "] " << row << "/" << d.pairs << " pairs (" << (100 * row / d.pairs) << "%)\n";
      log->flush();
      last_report = now;
    }
  }
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return d;
}

inline void write_split(OutputFiles& files, const SplitData& d, bool text) {
  auto npy = [&](const std::string& name, auto& data, std::size_t cols, const char* descr) {
    auto out = files.open(name);
    write_npy(out, descr, data, d.pairs, cols);
    OutputFiles::close(out, name);
  };
  npy(d.name + "_x.npy", d.x, d.beams, "<f4");
  npy(d.name + "_y.npy", d.y, d.beams, "<f4");
  npy(d.name + "_pose.npy", d.pose, 3, "<f4");
  npy(d.name + "_scene.npy", d.scene, 0, "<i4");
  if (!text) return;
  for (const auto& [suffix, data] : {std::pair<const char*, const std::vector<float>*>{"_x.txt", &d.x}, {"_y.txt", &d.y}}) {
    const std::string name = d.name + suffix;
    auto out = files.open(name);
    for (std::size_t r = 0; r < d.pairs; ++r) write_text_row(out, &(*data)[r * d.beams], d.beams);
    OutputFiles::close(out, name);
  }
}

inline void write_manifest(OutputFiles& files, const Recipe& rec, const std::vector<SplitData>& splits) {
  auto out = files.open("manifest.txt");
  char buf[64];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return std::string(buf);
  };
  out << "# hallucinate-sim dataset (see docs/dataset.md)\n"
      << "recipe = " << rec.path << "\nseed = " << rec.seed << "\nbeams = " << rec.laser.beams
      << "\nangle_min = " << num(rec.laser.angle_min()) << "\nangle_increment = " << num(rec.laser.angle_increment)
      << "\nmax_range = " << num(rec.laser.max_range) << "\nrange_min = " << num(rec.laser.range_min)
      << "\nlaser_height = " << num(rec.laser.height) << "\neps = " << num(rec.truth.eps)
      << "\nrobot_height = " << num(rec.truth.robot_height)
      << "\ntruth_source = " << (rec.source == TruthSource::camera ? "camera" : "analytic")
      << "\nx = metres; NaN = dropout; +inf = no return within max_range"
      << "\ny = metres, finite, in (0, max_range]; min(x, truth) where x is finite, else truth\n";
  for (const SplitData& d : splits)
    out << "split." << d.name << " = " << d.pairs << " pairs, " << d.scenes << " scenes\n";
  OutputFiles::close(out, "manifest.txt");
}

// Generates the recipe's splits into options.out_dir. All files appear only if all succeed.
inline std::vector<SplitData> generate_dataset(Recipe rec, const GenerateOptions& opt) {
  if (opt.beams) {
    rec.laser.beams = *opt.beams;
    if (rec.laser.beams == 0 || rec.laser.field_of_view() > two_pi + 1e-9)
      throw std::runtime_error("--beams " + std::to_string(*opt.beams) + " does not fit in 360 degrees at this angle increment");
    for (auto& [name, l] : rec.lasers) l.beams = rec.laser.beams;  // every sensor on the one grid
  }
  if (opt.seed) rec.seed = *opt.seed;
  const bool text = opt.text_output.value_or(rec.text_output);
  std::vector<const SplitSpec*> chosen;
  for (const std::string& name : opt.only_splits) {
    const SplitSpec* found = nullptr;
    for (const SplitSpec& s : rec.splits) found = s.name == name ? &s : found;
    if (!found) throw std::runtime_error(rec.path + ": no split named '" + name + "'");
  }
  for (const SplitSpec& s : rec.splits) {
    bool want = opt.only_splits.empty();
    for (const std::string& name : opt.only_splits) want |= name == s.name;
    if (want) chosen.push_back(&s);
  }
  // Scene seeds must never repeat across splits (test scenes unseen in training).
  std::set<std::uint64_t> seeds;
  for (const SplitSpec& s : rec.splits)
    for (long long k = 0; s.scenes_from.empty() && k < s.scenes; ++k)  // scenes_from: the same rooms on purpose
      if (!seeds.insert(scene_seed(rec.seed, s.name, static_cast<std::uint64_t>(k))).second)
        throw std::runtime_error("scene seed collision between splits; choose another seed");

  OutputFiles files(opt.out_dir);
  std::vector<SplitData> done;
  for (const SplitSpec* s : chosen) {
    done.push_back(generate_split(rec, *s, opt.log));
    write_split(files, done.back(), text);
    if (opt.log) {
      const SplitData& d = done.back();
      *opt.log << "[" << d.name << "] " << d.pairs << " pairs from " << d.scenes << " scenes in " << d.seconds
               << " s (" << static_cast<long long>(d.pairs / std::max(d.seconds, 1e-9)) << " pairs/s)\n";
    }
    // Keep memory flat on big runs: the arrays are on disk now.
    done.back().x = {};
    done.back().y = {};
    done.back().pose = {};
    done.back().scene = {};
  }
  write_manifest(files, rec, done);
  files.commit();
  return done;
}

}  // namespace hallucinate::sim

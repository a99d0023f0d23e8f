// Training pairs from a robot's own recording (hallucinate-label, docs/finetune.md): the paper's
// ground truth y = min(laser, camera) (eq. 2, groundtruth/depth_projection.hpp) on the beams its depth
// camera sees, a label mask of 0 on every other beam, cut into windows of the model's beams.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include <hallucinate/groundtruth/depth_projection.hpp>
#include <hallucinate/numbers.hpp>

#include "hallucinate_sim/geometry.hpp"
#include "hallucinate_sim/recording.hpp"

namespace hallucinate::labels {

struct Options {
  int window = 126;        // the model's beams
  int stride = 8;          // beams from one window to the next
  int min_labelled = 16;   // a window with fewer labelled beams teaches too little to keep
  groundtruth::HeightBand band;  // [eps, robot height]
  bool from_truth = false;  // label every beam from truth.npy (simulated recordings): the reference
};

// Pairs as hallucinate-train reads them: x the laser [metres], y the label (NaN where unlabelled),
// mask 1 / 0.
struct Pairs {
  int beams = 0;
  std::size_t count = 0;
  std::vector<float> x, y, mask;
};

// Beams whose whole width lies inside the camera's horizontal field of view (the row through the
// principal point: a pitched camera sees a little wider below it, never narrower).
inline std::vector<char> camera_view(const sim::RecordingInfo& r) {
  const auto& k = r.camera.intrinsics;
  const double cp = std::cos(r.camera.mount.pitch);
  auto bearing = [&](double u) { return std::atan2(-(u - k.cx) / k.fx, cp); };
  // Pixel columns reach from u = -0.5 to width - 0.5.
  const double left = bearing(-0.5), right = bearing(static_cast<double>(r.depth_width) - 0.5);
  std::vector<char> in(r.laser_beams, 0);
  for (std::size_t i = 0; i < r.laser_beams; ++i) {
    const double centre = r.laser_angle_min + static_cast<double>(i) * r.laser_angle_increment - r.camera.mount.yaw;
    const double a = sim::wrap_angle(centre - 0.5 * r.laser_angle_increment), b = sim::wrap_angle(centre + 0.5 * r.laser_angle_increment);
    in[i] = a >= right && b <= left && a <= b;
  }
  return in;
}

// One frame's labels over the whole scan: y (metres, NaN = unlabelled) and the mask.
inline void label_scan(const sim::RecordingInfo& r, const float* laser, const float* depth, const float* truth,
                       const Options& o, const std::vector<char>& view, std::vector<float>& camera,
                       float* y, float* mask) {
  const std::size_t n = r.laser_beams;
  if (o.from_truth) {
    for (std::size_t i = 0; i < n; ++i) {
      y[i] = truth[i];
      mask[i] = 1.f;
    }
    return;
  }
  camera.resize(n);
  const groundtruth::DepthImage image{depth, r.depth_width, r.depth_height, 0};
  const auto geometry = groundtruth::scan_geometry(r.laser_angle_min, r.laser_angle_increment, n);
  const Status s = groundtruth::project_depth_to_scan(image, r.camera, geometry, o.band, camera.data(), n);
  if (!s) throw std::runtime_error(std::string("depth projection: ") + s.message());
  for (std::size_t i = 0; i < n; ++i) {
    mask[i] = view[i] ? 1.f : 0.f;
    y[i] = view[i] ? groundtruth::fuse_beam(laser[i], camera[i]) : std::numeric_limits<float>::quiet_NaN();
  }
}

// The drive's camera points in the map frame (poses.npy), so that a frame's labels can use what the
// camera saw from elsewhere: a table top seen from 3 m is still there when the robot stands too close
// for the camera to see it, or faces away. Obstacles (points within the height band) go on a fine
// grid, observed space (any valid pixel, the floor included) on a coarse one; each cell keeps the
// frames that saw it, and a frame's labels use only what was seen within `window` frames of it
// (furniture stays; people move on).
class DriveMap {
 public:
  struct Pose {
    double x = 0, y = 0, yaw = 0;
  };
  explicit DriveMap(double obstacle_cell = 0.025, double seen_cell = 0.1) : fine_(obstacle_cell), coarse_(seen_cell) {}

  void add(std::uint32_t frame, const groundtruth::DepthImage& image, const groundtruth::DepthCamera& camera, Pose p,
           const groundtruth::HeightBand& band) {
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    const Status st = groundtruth::lift_depth_image(image, camera, [&](double x, double y, double z) {
      if (z > band.robot_height) return;  // above the robot: says nothing about its way
      const double mx = p.x + c * x - s * y, my = p.y + s * x + c * y;
      note(seen_[key(mx, my, coarse_)], frame);
      if (z < band.eps) return;  // the floor
      obstacles_.add_point(key(mx, my, fine_), mx, my, frame);
    });
    if (!st) throw std::runtime_error(std::string("depth image: ") + st.message());
  }

  // Per beam of a scan taken at pose p in frame `frame`: the distance to the nearest obstacle seen
  // within `window` frames and `max_range` metres (+inf: none).
  void nearest(std::uint32_t frame, std::uint32_t window, Pose p, double angle_min, double increment, std::size_t beams,
               double max_range, float* out) const {
    for (std::size_t i = 0; i < beams; ++i) out[i] = std::numeric_limits<float>::infinity();
    cover(
        obstacles_, [&](const Cell& o) { return o.points >= min_points && within(o.frames, frame, window); }, p, angle_min,
        increment, beams, max_range, [&](bool, std::size_t b, float d) { out[b] = std::min(out[b], d); });
  }

  // Whether the camera saw every 5 cm of the ray from `from` to `to` metres at `bearing` (laser frame)
  // within `window` frames.
  bool seen_along(std::uint32_t frame, std::uint32_t window, Pose p, double bearing, double from, double to) const {
    const double a = p.yaw + bearing, c = std::cos(a), s = std::sin(a);
    for (double r = from; r <= to; r += 0.05) {
      const auto it = seen_.find(key(p.x + r * c, p.y + r * s, coarse_));
      if (it == seen_.end() || !within(it->second, frame, window)) return false;
    }
    return true;
  }

  // The drive's laser returns within `reach` metres, in the map frame. A surface the laser hits
  // from many poses is there even where one scan's beam went through it: glass, which a laser
  // returns from only now and then and a depth camera sees through, or a dark surface that dropped
  // the beam. Each return falls in a cell of the obstacle grid's size; nearest_return reads them.
  void add_scan(std::uint32_t frame, Pose p, double angle_min, double increment, const float* ranges, std::size_t beams,
                double reach) {
    for (std::size_t i = 0; i < beams; ++i) {
      const double r = ranges[i];
      if (!(r > 0.0 && r <= reach)) continue;  // no return (inf, NaN), or too far to place well
      const double a = p.yaw + angle_min + static_cast<double>(i) * increment;
      const double mx = p.x + r * std::cos(a), my = p.y + r * std::sin(a);
      returns_.add_point(key(mx, my, fine_), mx, my, frame);
    }
  }

  // Per beam: the distance to the nearest cell the laser returned from in at least `min_frames`
  // frames within `window` frames of `frame`, the frame itself left out (+inf: none). A cell covers
  // the beams within its width, as a camera cell does: glass returns are sparse, and binned to one
  // beam each they leave most of a glass wall's beams uncovered (in the study's second building a
  // third of the hidden beams caught instead of three quarters). The price is a thin obstacle's
  // cell reaching the beams beside it near the robot (a 2.5 cm cell is wider than a beam within
  // 2.9 m), which went past it: a few tenths of a point more labels that are too near
  // (docs/finetune.md).
  // With `stray` also the distance to the nearest cell returned from in any of those frames, from
  // the same pass.
  void nearest_return(std::uint32_t frame, std::uint32_t window, std::uint32_t min_frames, Pose p, double angle_min,
                      double increment, std::size_t beams, double max_range, float* out, float* stray = nullptr) const {
    for (std::size_t i = 0; i < beams; ++i) {
      out[i] = std::numeric_limits<float>::infinity();
      if (stray) stray[i] = out[i];
    }
    cover(
        returns_, [&](const Cell& o) { return frames_within(o.frames, frame, window, true); }, p, angle_min, increment,
        beams, max_range, [&](std::size_t frames, std::size_t b, float d) {
          if (frames >= min_frames) out[b] = std::min(out[b], d);
          if (stray) stray[b] = std::min(stray[b], d);
        });
  }

  std::size_t obstacle_cells() const noexcept { return obstacles_.size(); }
  std::uint32_t min_points = 1;  // a cell with fewer points over the drive is taken for depth noise

 private:
  // A map cell: where its points lie (their mean, not the cell's centre), how many, and the frames
  // they came from, in order.
  struct Cell {
    double x = 0, y = 0;
    std::vector<std::uint32_t> frames;
    std::uint32_t points = 0;
  };
  struct Cells {
    std::vector<Cell> list;
    std::unordered_map<std::int64_t, std::size_t> index;
    std::size_t size() const noexcept { return list.size(); }
    void add_point(std::int64_t k, double x, double y, std::uint32_t frame) {
      auto it = index.find(k);
      if (it == index.end()) {
        it = index.emplace(k, list.size()).first;
        list.emplace_back();
      }
      Cell& c = list[it->second];
      note(c.frames, frame);
      ++c.points;
      c.x += (x - c.x) / c.points;
      c.y += (y - c.y) / c.points;
    }
  };
  // Calls put(kept, beam, distance) for every beam each cell of `cells` covers, where kept =
  // keep(cell) and the cell is skipped when it is false or 0. A cell stands for a patch of surface its
  // own size: it covers the beams within its angular width (near the robot a cell is wider than a
  // beam; binned to one beam only, the patches of one surface would leave gaps between them).
  template <class Keep, class Put>
  void cover(const Cells& cells, Keep keep, Pose p, double angle_min, double increment, std::size_t beams,
             double max_range, Put put) const {
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    for (const Cell& o : cells.list) {
      const double dx = o.x - p.x, dy = o.y - p.y;
      if (std::fabs(dx) > max_range || std::fabs(dy) > max_range) continue;
      const double d = std::hypot(dx, dy);
      if (d > max_range || d < 1e-6) continue;
      const auto kept = keep(o);
      if (!kept) continue;
      const double lx = c * dx + s * dy, ly = -s * dx + c * dy;  // into the laser frame
      const double bearing = std::atan2(ly, lx), half = std::atan2(0.5 * fine_, d);
      const double first = std::ceil((bearing - half - angle_min) / increment - 0.5);
      const double last = std::floor((bearing + half - angle_min) / increment + 0.5);
      for (double b = std::max(first, 0.0); b <= last && b < static_cast<double>(beams); b += 1.0)
        put(kept, static_cast<std::size_t>(b), static_cast<float>(d));
    }
  }
  static std::int64_t key(double x, double y, double cell) {
    const auto ix = static_cast<std::int64_t>(std::floor(x / cell)), iy = static_cast<std::int64_t>(std::floor(y / cell));
    return (ix << 32) ^ (iy & 0xffffffffLL);
  }
  static void note(std::vector<std::uint32_t>& frames, std::uint32_t frame) {
    if (frames.empty() || frames.back() != frame) frames.push_back(frame);  // frames arrive in order
  }
  // How many of `frames` lie within `window` frames of `frame` (both ends included), `frame` itself
  // left out if asked.
  static std::size_t frames_within(const std::vector<std::uint32_t>& frames, std::uint32_t frame, std::uint32_t window,
                                   bool leave_out_frame = false) {
    const std::uint32_t lo = frame > window ? frame - window : 0;
    const std::uint64_t hi = std::uint64_t{frame} + window;  // no wrap past 2^32
    const auto first = std::lower_bound(frames.begin(), frames.end(), lo);
    const auto last = std::upper_bound(first, frames.end(), hi, [](std::uint64_t v, std::uint32_t f) { return v < f; });
    const auto n = static_cast<std::size_t>(last - first);
    return leave_out_frame && std::binary_search(first, last, frame) ? n - 1 : n;
  }
  static bool within(const std::vector<std::uint32_t>& frames, std::uint32_t frame, std::uint32_t window) {
    return frames_within(frames, frame, window) > 0;
  }
  double fine_, coarse_;
  Cells obstacles_, returns_;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> seen_;
};

// How far a beam's own reading says it went: a no-return (+inf) or a dropout (NaN) past anything a
// map holds, a "too close" (-inf) nowhere.
inline double beam_reach(float reading) {
  if (std::isnan(reading) || reading == std::numeric_limits<float>::infinity()) return std::numeric_limits<double>::infinity();
  return std::max(0.0, static_cast<double>(reading));
}

// A surface the laser map holds more than this far before a beam's own return is one the beam went
// past. Nearer to its own return, a neighbouring cell of the same surface (a wall met at a grazing
// angle) would pull the label in.
inline constexpr double passed_by = 0.3;

// One beam's label with the drive's laser map (DriveMap::nearest_return): `surface`, the nearest cell
// the laser returned from in several frames, bounds the label where the beam went past it.
inline float label_with_returns(float label, float laser, float surface) {
  return surface < beam_reach(laser) - passed_by ? groundtruth::fuse_beam(label, surface) : label;
}

// Whether the laser map doubts a beam's label: the laser returned from `stray`, a cell it returned
// from in one frame or more, well before this beam's return, and the label does not reach it. One
// return is not enough to label a surface there (noise, a person walking by), and too much to
// label the way free: the beam is left out.
inline bool doubted_by_returns(float label, float laser, float stray) {
  return stray < beam_reach(laser) - passed_by && !(label <= stray + 0.05f);
}

// Appends the windows of one labelled scan that hold at least min_labelled labelled beams.
inline void add_windows(const float* laser, const float* y, const float* mask, int beams, const Options& o, Pairs& out) {
  if (beams < o.window) throw std::runtime_error("the laser has " + std::to_string(beams) + " beams, fewer than the model's " + std::to_string(o.window));
  out.beams = o.window;
  std::vector<int> starts;
  for (int s = 0; s + o.window <= beams; s += o.stride) starts.push_back(s);
  if (starts.back() != beams - o.window) starts.push_back(beams - o.window);  // the scan's far end too
  for (int s : starts) {
    int labelled = 0;
    for (int i = 0; i < o.window; ++i) labelled += mask[s + i] != 0.f;
    if (labelled < o.min_labelled) continue;
    out.x.insert(out.x.end(), laser + s, laser + s + o.window);
    out.y.insert(out.y.end(), y + s, y + s + o.window);
    out.mask.insert(out.mask.end(), mask + s, mask + s + o.window);
    ++out.count;
  }
}

}  // namespace hallucinate::labels

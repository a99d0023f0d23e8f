// The 2D laser and the analytic ground truth (paper eq. 1), cast together in one pass.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "hallucinate_sim/rng.hpp"
#include "hallucinate_sim/scene.hpp"

namespace hallucinate::sim {

// Laser model. Beams are centred on the robot's forward direction: beam i points at
// angle_min() + i * angle_increment, counter-clockwise (ROS LaserScan).
struct LaserSpec {
  std::size_t beams = 126;
  double angle_increment = deg(0.5);
  double max_range = 30.0;
  double range_min = 0.05;
  double height = 0.21;  // h*: the plane the laser scans [m above floor]
  double noise_sigma_min = 0.01, noise_sigma_max = 0.03;  // per-scan sigma drawn in this range [m]
  double quantisation = 0.01;  // reported ranges are multiples of this (0: none)
  double dropout_probability = 0.002;  // a beam reports NaN
  double glass_return_probability = 0.0;  // a beam whose first hit is glass returns from it
  // Real lasers (docs/dataset.md, "Real lasers"). At their defaults none of these draws a random
  // number, so every earlier split is byte-identical.
  double height_max = 0;                // > height: each scene's laser height is drawn in [height, height_max]
  double laser_increment = 0;           // > 0: the laser's own beam spacing [rad], resampled to angle_increment
  double mixed_pixel_probability = 0;   // at a depth edge, the return lands between the two surfaces
  double grazing_dropout_probability = 0;  // a beam meeting its surface beyond grazing_angle returns nothing
  double grazing_angle = 1.22;          // [rad] from the surface normal (70 degrees)
  double angular_jitter = 0;            // [rad] sigma of each scan's yaw offset of the laser against the robot
  // [m] the laser's own reach: beyond it, no return (+inf), as a 5.6 m or 10 m laser reports the far
  // end of a corridor or an open door; the truth still goes to max_range. 0: max_range. With
  // reach_max > reach each scene draws its own in [reach, reach_max].
  double reach = 0, reach_max = 0;

  double angle_min() const { return -0.5 * static_cast<double>(beams - 1) * angle_increment + centre_offset; }
  double angle(std::size_t i) const { return angle_min() + static_cast<double>(i) * angle_increment; }
  double field_of_view() const { return static_cast<double>(beams) * angle_increment; }

  // SICK S300 as on the Care-O-bot: 0.5 deg steps, 30 m, 0.01 m units, 0.21 m high.
  static LaserSpec s300(std::size_t beam_count = 126) {
    LaserSpec l;
    l.beams = beam_count;
    return l;
  }
  // An ideal laser: no noise, no quantisation, no dropouts (for tests and pictures).
  LaserSpec noiseless() const {
    LaserSpec l = *this;
    l.noise_sigma_min = l.noise_sigma_max = 0;
    l.quantisation = 0;
    l.dropout_probability = 0;
    l.glass_return_probability = 0;
    l.mixed_pixel_probability = l.grazing_dropout_probability = l.angular_jitter = 0;
    return l;
  }
  // The laser as it scans when its beam spacing differs from the model grid's: the same first beam,
  // as many of its own beams as fit in the grid's span.
  bool resampled() const { return laser_increment > 0 && std::abs(laser_increment - angle_increment) > 1e-12; }
  LaserSpec native() const {
    LaserSpec l = *this;
    if (!resampled()) return l;
    const double span = static_cast<double>(beams - 1) * angle_increment;
    l.beams = static_cast<std::size_t>(std::floor(span / laser_increment + 1e-9)) + 1;
    l.angle_increment = laser_increment;
    l.laser_increment = 0;
    l.centre_offset = 0;
    l.centre_offset = angle_min() - l.angle_min();  // keep the first beam where the grid's is
    return l;
  }
  double centre_offset = 0;  // [rad] added to angle_min(): a native laser starts at the grid's first beam
};

// Which heights are obstacles for the robot: [eps, robot_height] (paper: eps = 0.05 m, H).
struct TruthSpec {
  double eps = 0.05;
  double robot_height = 1.5;
  double robot_radius = 0.3;  // clearance kept around sampled robot poses
};

// Noise-free distances per beam, before the sensor model is applied.
struct BeamDistances {
  std::vector<double> solid;  // nearest laser-visible part at the laser height
  std::vector<double> glass;  // nearest glass part at the laser height
  std::vector<double> truth;  // nearest part meeting [eps, H], any material (eq. 1)
};

// Casts all beams of one scan against a scene. Prepared once per scene, used for many poses.
class ScanCaster {
 public:
  ScanCaster(const Scene& scene, const LaserSpec& laser, const TruthSpec& truth) : laser_(laser) {
    for (const Part& p : scene.parts) {
      const bool at_laser = p.z_min <= laser.height && laser.height <= p.z_max;
      const std::uint8_t flags = static_cast<std::uint8_t>(
          (at_laser && laser_visible(p.material) ? kSolid : 0) |
          (at_laser && p.material == Material::glass ? kGlass : 0) |
          (p.z_max >= truth.eps && p.z_min <= truth.robot_height ? kTruth : 0));
      if (flags != 0) parts_.push_back({p.footprint, flags});
    }
    cos_.resize(laser.beams);
    sin_.resize(laser.beams);
    for (std::size_t i = 0; i < laser.beams; ++i) {
      cos_[i] = std::cos(laser.angle(i));
      sin_[i] = std::sin(laser.angle(i));
    }
  }

  const LaserSpec& laser() const { return laser_; }

  // Noise-free distances from `pose`; beams with nothing within max_range get inf.
  void cast(Pose2D pose, BeamDistances& out) const {
    const std::size_t n = laser_.beams;
    out.solid.assign(n, inf);
    out.glass.assign(n, inf);
    out.truth.assign(n, inf);
    const Vec2 o{pose.x, pose.y};
    const double cy = std::cos(pose.yaw), sy = std::sin(pose.yaw);
    for (const Prepared& p : parts_) {
      std::size_t ranges[4];
      const std::size_t count = beam_ranges(p.footprint, pose, ranges);
      for (std::size_t r = 0; r < count; r += 2) {
        for (std::size_t i = ranges[r]; i <= ranges[r + 1]; ++i) {
          const Vec2 d{cy * cos_[i] - sy * sin_[i], sy * cos_[i] + cy * sin_[i]};
          const double t = ray_hit(p.footprint, o, d);
          if (t > laser_.max_range) continue;
          if ((p.flags & kSolid) && t < out.solid[i]) out.solid[i] = t;
          if ((p.flags & kGlass) && t < out.glass[i]) out.glass[i] = t;
          if ((p.flags & kTruth) && t < out.truth[i]) out.truth[i] = t;
        }
      }
    }
  }

 private:
  static constexpr std::uint8_t kSolid = 1, kGlass = 2, kTruth = 4;
  struct Prepared {
    Footprint footprint;
    std::uint8_t flags;
  };

  // Beams whose direction can meet the footprint, as up to two inclusive index ranges
  // (two when the footprint straddles the seam of a 360-degree ring). Returns 2 * range count.
  std::size_t beam_ranges(const Footprint& f, Pose2D pose, std::size_t* out) const {
    const std::size_t n = laser_.beams;
    const Vec2 o{pose.x, pose.y};
    double centre, half;  // angular span of the footprint seen from the laser, robot frame
    if (f.kind == Footprint::Kind::circle) {
      const Vec2 d = f.centre - o;
      const double dist = norm(d);
      if (dist - f.radius > laser_.max_range) return 0;
      if (dist <= f.radius) return all(out);
      centre = std::atan2(d.y, d.x) - pose.yaw;
      half = std::asin(f.radius / dist);
    } else {
      if (norm(f.centre - o) - f.radius > laser_.max_range) return 0;
      // Exact span of a convex polygon from outside: extreme vertex bearings about the first.
      const Vec2 d0 = f.vertices[0] - o;
      const double ref = std::atan2(d0.y, d0.x);
      double lo = 0, hi = 0;
      for (std::size_t k = 1; k < f.vertex_count; ++k) {
        const Vec2 d = f.vertices[k] - o;
        const double a = wrap_angle(std::atan2(d.y, d.x) - ref);
        lo = std::min(lo, a);
        hi = std::max(hi, a);
      }
      // Inside (or nearly on) the polygon the bearings surround the laser.
      if (hi - lo >= pi - 1e-9) return all(out);
      centre = ref + 0.5 * (lo + hi) - pose.yaw;
      half = 0.5 * (hi - lo);
    }
    const double margin = 1e-7, inc = laser_.angle_increment;
    half += margin;
    // Offset of the span's start from beam 0, in [0, 2pi).
    double s = std::fmod(centre - half - laser_.angle_min(), two_pi);
    if (s < 0) s += two_pi;
    std::size_t count = 0;
    for (double shift : {0.0, -two_pi}) {
      const double a = s + shift, b = s + shift + 2 * half;
      const double first = std::max(0.0, std::ceil(a / inc));
      const double last = std::min(static_cast<double>(n - 1), std::floor(b / inc));
      if (first <= last) {
        out[count++] = static_cast<std::size_t>(first);
        out[count++] = static_cast<std::size_t>(last);
      }
    }
    return count;
  }
  std::size_t all(std::size_t* out) const {
    out[0] = 0;
    out[1] = laser_.beams - 1;
    return 2;
  }

  LaserSpec laser_;
  std::vector<Prepared> parts_;
  std::vector<double> cos_, sin_;
};

// Applies the sensor model to noise-free distances, giving what the laser reports:
// a range in [range_min, reach], NaN for a dropout, +inf for no return within the reach (max_range
// unless the laser's own reach is shorter).
// Mixed pixels: at a depth edge a real laser's spot covers both surfaces and may report a range
// between them. Grazing dropouts: a surface met far from its normal sends too little light back.
// The incidence is estimated from the neighbouring beams' ranges (the surface's slope along the scan).
inline double incidence(const BeamDistances& d, const LaserSpec& laser, std::size_t i) {
  if (i == 0 || i + 1 >= laser.beams) return 0;
  const double a = d.solid[i - 1], b = d.solid[i], c = d.solid[i + 1];
  if (!(a < inf && b < inf && c < inf) || std::abs(a - c) > 0.25 * b) return 0;  // an edge, not a slope
  const double slope = (c - a) / (2 * laser.angle_increment * b);  // d(ln r)/d(theta) = tan(incidence)
  return std::atan(std::abs(slope));
}

inline void measure(const BeamDistances& d, const LaserSpec& laser, Rng& rng, float* x) {
  const double sigma = laser.noise_sigma_min == laser.noise_sigma_max
                           ? laser.noise_sigma_min
                           : rng.uniform(laser.noise_sigma_min, laser.noise_sigma_max);
  const double reach = laser.reach > 0 ? laser.reach : laser.max_range;
  for (std::size_t i = 0; i < laser.beams; ++i) {
    double r = d.solid[i];
    if (d.glass[i] < r && laser.glass_return_probability > 0 && rng.chance(laser.glass_return_probability))
      r = d.glass[i];
    if (laser.mixed_pixel_probability > 0 && r < inf) {
      // The farther neighbour across an edge (a jump of more than 0.3 m): the spot straddles both.
      double far = r;
      for (std::size_t j : {i - 1, i + 1})
        if (j < laser.beams && d.solid[j] > r + 0.3) far = std::max(far, std::min(d.solid[j], laser.max_range));
      if (far > r && rng.chance(laser.mixed_pixel_probability)) r += rng.uniform() * (far - r);
    }
    if (laser.grazing_dropout_probability > 0 && r < inf && incidence(d, laser, i) > laser.grazing_angle &&
        rng.chance(laser.grazing_dropout_probability)) {
      x[i] = std::numeric_limits<float>::infinity();  // no light back: "no return", as real drivers say
      continue;
    }
    if (laser.dropout_probability > 0 && rng.chance(laser.dropout_probability)) {
      x[i] = std::numeric_limits<float>::quiet_NaN();
      continue;
    }
    if (!(r <= laser.max_range)) {
      x[i] = std::numeric_limits<float>::infinity();
      continue;
    }
    if (sigma > 0) r += sigma * rng.normal();
    if (laser.quantisation > 0) r = std::round(r / laser.quantisation) * laser.quantisation;
    // A shorter reach decides on the noisy reading, after the noise draw (and a mixed pixel's, whose
    // far surface may lie beyond it): a laser of another reach then sees the same scene with the same
    // random draws, and differs only on the beams it cannot reach. Compared as the float it reports,
    // so a reading of exactly the reach (5.60 m at 5.6 m) is a return.
    if (reach < laser.max_range && static_cast<float>(r) > static_cast<float>(reach)) {
      x[i] = std::numeric_limits<float>::infinity();
      continue;
    }
    x[i] = static_cast<float>(std::clamp(r, laser.range_min, reach));
  }
}

// The ground truth stored with x: the paper's y = min(x, y_true) where the laser has a range
// (so y <= x there), and the analytic truth where it has none (NaN dropout, +inf no return).
// Nothing within max_range is stored as max_range, so y is always finite, in (0, max_range].
inline void truth_for(const BeamDistances& d, const float* x, const LaserSpec& laser, float* y) {
  for (std::size_t i = 0; i < laser.beams; ++i) {
    const float t = static_cast<float>(std::min(d.truth[i], laser.max_range));
    y[i] = std::isfinite(x[i]) ? std::min(x[i], t) : t;
  }
}

}  // namespace hallucinate::sim

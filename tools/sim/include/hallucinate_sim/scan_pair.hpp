// One training example: the laser scan x a robot would record at a pose, and its ground truth y.
#pragma once

#include <optional>
#include <vector>

#include "hallucinate/groundtruth/depth_projection.hpp"
#include "hallucinate/scan/grid.hpp"
#include "hallucinate_sim/camera.hpp"
#include "hallucinate_sim/laser.hpp"

namespace hallucinate::sim {

struct ScanPair {
  Pose2D pose;
  std::vector<float> x;  // laser: metres, NaN = dropout, +inf = no return within max_range
  std::vector<float> y;  // ground truth: metres, finite, y <= x wherever x is finite
};

// Draws a robot pose in the scene's free space, at least robot_radius from every obstacle.
// With probability look_at the robot faces a random piece of furniture (it is in the scan).
inline std::optional<Pose2D> sample_pose(const Scene& s, const TruthSpec& truth, const LaserSpec& laser,
                                         double look_at, Rng& r, int attempts = 200) {
  double total = 0;
  for (const Region& g : s.free_space) total += g.area();
  if (!(total > 0)) return std::nullopt;
  std::vector<std::size_t> furniture;
  for (std::size_t k = 0; k < s.objects.size(); ++k)
    if (is_furniture(s.objects[k].family)) furniture.push_back(k);
  for (int k = 0; k < attempts; ++k) {
    double u = r.uniform() * total;
    const Region* g = &s.free_space.back();
    for (const Region& c : s.free_space) {
      if (u < c.area()) {
        g = &c;
        break;
      }
      u -= c.area();
    }
    const Vec2 p{r.uniform(g->x0, g->x1), r.uniform(g->y0, g->y1)};
    bool clear = true;
    for (const Part& part : s.parts) {
      if (part.z_max < truth.eps || part.z_min > truth.robot_height) continue;
      if (distance_to(part.footprint, p) < truth.robot_radius) {
        clear = false;
        break;
      }
    }
    if (!clear) continue;
    double yaw = r.uniform(-pi, pi);
    if (!furniture.empty() && r.chance(look_at)) {
      const Pose2D& o = s.objects[furniture[static_cast<std::size_t>(r.integer(0, static_cast<int>(furniture.size()) - 1))]].pose;
      const double spread = 0.4 * std::min(laser.field_of_view(), pi);
      yaw = wrap_angle(std::atan2(o.y - p.y, o.x - p.x) + r.uniform(-spread, spread));
    }
    return Pose2D{p.x, p.y, yaw};
  }
  return std::nullopt;
}

// Makes scan pairs for many poses of one scene.
class PairSimulator {
 public:
  PairSimulator(const Scene& scene, const LaserSpec& laser, const TruthSpec& truth,
                const DepthCameraSpec* camera = nullptr)
      : scene_(scene), caster_(scene, laser, truth), truth_(truth), camera_(camera) {
    if (laser.resampled() || laser.angular_jitter > 0) native_.emplace(scene, laser.native(), truth);
    if (laser.resampled()) {
      // The front end's rule (hallucinate/scan/grid.hpp): each model beam takes the minimum of the
      // laser beams that overlap it, so training sees what a robot with this laser feeds the network.
      const scan::Grid grid{laser.angle_min(), laser.angle_increment, static_cast<int>(laser.beams), false};
      const LaserSpec& n = native_->laser();
      spans_.resize(n.beams);
      for (std::size_t k = 0; k < n.beams; ++k) spans_[k] = grid.span(n.angle(k), n.angle_increment);
    }
  }

  // x from the laser model; y analytic (eq. 1, fused as min(x, y_true)), or, when a camera is
  // given, the paper's pipeline: a simulated depth image projected to 1D and fused with x.
  void simulate(Pose2D pose, Rng& rng, float* x, float* y) {
    const LaserSpec& laser = caster_.laser();
    caster_.cast(pose, d_);
    if (native_) {
      // The laser itself: its own beams, turned by this scan's jitter; the truth stays on the grid.
      Pose2D turned = pose;
      if (laser.angular_jitter > 0) turned.yaw += laser.angular_jitter * rng.normal();
      native_->cast(turned, native_d_);
      const LaserSpec& n = native_->laser();
      native_x_.resize(n.beams);
      measure(native_d_, n, rng, native_x_.data());
      if (laser.resampled()) resample(native_x_.data(), x, laser.beams);
      else std::copy(native_x_.begin(), native_x_.end(), x);
    } else {
      measure(d_, laser, rng, x);
    }
    if (camera_ == nullptr) {
      truth_for(d_, x, laser, y);
      return;
    }
    render_depth(scene_, *camera_, pose, &rng, image_);
    const groundtruth::DepthImage img{image_.data(), camera_->width, camera_->height, 0};
    const groundtruth::ScanGeometry geo =
        groundtruth::scan_geometry(laser.angle_min(), laser.angle_increment, laser.beams);
    const groundtruth::HeightBand band{truth_.eps, truth_.robot_height};
    camera_ranges_.resize(laser.beams);
    groundtruth::ground_truth_from_depth(img, camera_->model(), geo, band, x, laser.beams, camera_ranges_.data(),
                                         camera_ranges_.size(), y, laser.beams);
    // Where neither sensor saw anything, store what the authors' loader would: max_range.
    for (std::size_t i = 0; i < laser.beams; ++i)
      if (!std::isfinite(y[i])) y[i] = static_cast<float>(laser.max_range);
  }

  ScanPair simulate(Pose2D pose, Rng& rng) {
    ScanPair p;
    p.pose = pose;
    p.x.resize(caster_.laser().beams);
    p.y.resize(caster_.laser().beams);
    simulate(pose, rng, p.x.data(), p.y.data());
    return p;
  }
  // Noise-free distances of the last simulate() (solid / glass at laser height, eq. 1 truth).
  const BeamDistances& distances() const { return d_; }

 private:
  // Grid beam j: the smallest finite reading of the laser beams over it; +inf if one said "no return"
  // and none read a range; NaN if all were dropouts.
  void resample(const float* native, float* x, std::size_t beams) const {
    for (std::size_t j = 0; j < beams; ++j) x[j] = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t k = 0; k < spans_.size(); ++k) {
      for (int i = 0; i < spans_[k].count; ++i) {
        float& g = x[static_cast<std::size_t>(spans_[k].first + i)];
        const float v = native[k];
        if (std::isnan(v)) continue;
        if (std::isnan(g) || v < g) g = v;
      }
    }
  }

  const Scene& scene_;
  ScanCaster caster_;
  std::optional<ScanCaster> native_;  // the laser's own beams, when they are not the grid's
  std::vector<scan::BeamSpan> spans_;
  BeamDistances native_d_;
  std::vector<float> native_x_;
  TruthSpec truth_;
  const DepthCameraSpec* camera_;
  BeamDistances d_;
  std::vector<float> image_, camera_ranges_;
};

}  // namespace hallucinate::sim

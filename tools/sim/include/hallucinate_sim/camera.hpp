// A simulated depth camera (Asus Xtion / Kinect v1 style) rendering 2.5D scenes, so the paper's
// depth-image ground-truth pipeline can be run and checked against the analytic truth.
#pragma once

#include <cmath>
#include <limits>
#include <vector>

#include "hallucinate/groundtruth/depth_projection.hpp"
#include "hallucinate_sim/rng.hpp"
#include "hallucinate_sim/scene.hpp"

namespace hallucinate::sim {

struct DepthCameraSpec {
  std::size_t width = 320, height = 240;
  double hfov = deg(58), vfov = deg(45);
  double min_depth = 0.5, max_depth = 4.0;
  double mount_height = 1.0;   // optical centre above the floor [m]
  double pitch = deg(15);      // > 0 looks down
  double yaw = 0;              // relative to the laser's forward direction
  // Axial noise sigma(z) = a + b * (z - 0.4)^2 (structured-light model of Nguyen et al. 2012).
  double noise_a = 0.0012, noise_b = 0.0019;

  double sigma(double z) const { return noise_a + noise_b * (z - 0.4) * (z - 0.4); }
  groundtruth::DepthCamera model() const {
    groundtruth::DepthCamera c;
    c.intrinsics.fx = 0.5 * static_cast<double>(width) / std::tan(0.5 * hfov);
    c.intrinsics.fy = 0.5 * static_cast<double>(height) / std::tan(0.5 * vfov);
    c.intrinsics.cx = 0.5 * static_cast<double>(width) - 0.5;
    c.intrinsics.cy = 0.5 * static_cast<double>(height) - 0.5;
    c.mount.height = mount_height;
    c.mount.pitch = pitch;
    c.mount.yaw = yaw;
    c.limits.min_depth = min_depth;
    c.limits.max_depth = max_depth;
    return c;
  }
};

// Renders the depth image (row-major, metres along the optical axis, NaN = no reading) seen
// from the laser pose `pose`. Glass is invisible; the floor is a surface at z = 0.
// With `rng` null the image is noise-free.
inline void render_depth(const Scene& scene, const DepthCameraSpec& cam, Pose2D pose, Rng* rng,
                         std::vector<float>& image) {
  const auto model = cam.model();
  const auto& k = model.intrinsics;
  image.assign(cam.width * cam.height, std::numeric_limits<float>::quiet_NaN());
  const double cp = std::cos(cam.pitch), sp = std::sin(cam.pitch);
  const double yaw = pose.yaw + cam.yaw, cyaw = std::cos(yaw), syaw = std::sin(yaw);
  const Vec2 o{pose.x, pose.y};
  for (std::size_t v = 0; v < cam.height; ++v) {
    for (std::size_t u = 0; u < cam.width; ++u) {
      // Ray with unit optical depth, so the hit parameter is the depth itself.
      const double right = (static_cast<double>(u) - k.cx) / k.fx;
      const double down = (static_cast<double>(v) - k.cy) / k.fy;
      const double bx = 1.0, by = -right, bz = -down;
      const double px = bx * cp + bz * sp, dz = -bx * sp + bz * cp;
      const Vec2 d{px * cyaw - by * syaw, px * syaw + by * cyaw};
      double best = dz < 0 ? -cam.mount_height / dz : inf;  // floor
      for (const Part& p : scene.parts) {
        if (!camera_visible(p.material)) continue;
        double t0, t1;
        if (!ray_interval(p.footprint, o, d, t0, t1)) continue;
        // Intersect the plan interval with the height slab of the part.
        double z0 = -inf, z1 = inf;
        if (dz != 0) {
          const double a = (p.z_min - cam.mount_height) / dz, b = (p.z_max - cam.mount_height) / dz;
          z0 = std::min(a, b);
          z1 = std::max(a, b);
        } else if (cam.mount_height < p.z_min || cam.mount_height > p.z_max) {
          continue;
        }
        const double enter = std::max({t0, z0, 0.0}), leave = std::min(t1, z1);
        if (enter <= leave && enter < best) best = enter;
      }
      if (!(best < inf)) continue;
      double z = best;
      if (rng != nullptr) z += cam.sigma(z) * rng->normal();
      if (z < cam.min_depth || z > cam.max_depth) continue;
      image[v * cam.width + u] = static_cast<float>(z);
    }
  }
}

}  // namespace hallucinate::sim

// Depth image -> 1D "closest obstacle per beam" (the paper's ground-truth step, sec. III-A).
//
// Every valid depth pixel is lifted to 3D in the robot (laser) frame; points whose height above
// the floor is outside [eps, H] are dropped (floor, ceiling, things the robot passes under); the
// rest are binned by bearing into the laser's beams and each beam keeps its closest point.
// Binning by each point's own bearing (rather than by image column) stays exact when the camera
// is pitched, where one image column does not lie on one bearing. This is the same
// min-over-heights rule as pointcloud_to_laserscan.
//
// Header-only, std-only, no heap allocation: the caller owns every buffer.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "../numbers.hpp"
#include "../scan/view.hpp"
#include "../status.hpp"

namespace hallucinate::groundtruth {

// A depth image as most drivers publish it: row-major, metres of depth along the optical axis
// (z of the optical frame, not the Euclidean ray length). NaN, +-inf and 0 mean "no reading".
struct DepthImage {
  const float* depth = nullptr;
  std::size_t width = 0;
  std::size_t height = 0;
  std::size_t row_stride = 0;  // floats from one row to the next; 0 means tightly packed (= width)
};

// Pinhole model in the OpenCV optical frame: x right, y down, z forward; pixel (u, v) = column, row.
struct PinholeIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

// Where the camera sits relative to the laser, in the laser's frame (ROS: x forward, y left, z up).
// pitch > 0 tilts the camera's view DOWN toward the floor (rotation about +y, REP 103);
// yaw > 0 turns it counter-clockwise. x, y shift the optical centre in the plane (often 0).
struct CameraMount {
  double height = 0;  // optical centre above the floor [m]
  double pitch = 0;   // [rad]
  double yaw = 0;     // [rad], relative to the laser's 0 angle
  double x = 0;       // [m]
  double y = 0;       // [m]
};

// Depths outside [min_depth, max_depth] are treated as invalid (sensor's trusted window).
struct DepthLimits {
  double min_depth = 0.0;
  double max_depth = std::numeric_limits<double>::infinity();
};

struct DepthCamera {
  PinholeIntrinsics intrinsics;
  CameraMount mount;
  DepthLimits limits;
};

// The laser scan the projection is binned into: the scan front end's ScanGeometry (a LaserScan
// without its data, e.g. scan::view_of(msg).geometry()). Beam i points at angle_min + i *
// angle_increment (counter-clockwise, ROS LaserScan convention); a scan covering 360 degrees wraps
// around. Only angle_min, angle_increment and count are read (angle_increment must be positive);
// angle_max and the range limits are not.
using ScanGeometry = scan::ScanGeometry;

// The geometry of `beam_count` beams from angle_min, angle_increment apart (angle_max filled in,
// range limits left 0: the ground truth does not read them).
inline ScanGeometry scan_geometry(double angle_min, double angle_increment, std::size_t beam_count) {
  ScanGeometry g;
  g.angle_min = static_cast<float>(angle_min);
  g.angle_increment = static_cast<float>(angle_increment);
  g.count = beam_count > static_cast<std::size_t>(std::numeric_limits<int>::max()) ? 0 : static_cast<int>(beam_count);
  const double last = beam_count > 0 ? static_cast<double>(beam_count - 1) : 0.0;
  g.angle_max = static_cast<float>(angle_min + last * angle_increment);
  return g;
}

// Heights that count as obstacles: [eps, robot_height] above the floor (paper: eps = 0.05 m, H).
struct HeightBand {
  double eps = 0.05;
  double robot_height = 1.5;
};

namespace detail {

using hallucinate::two_pi;

// The angles are floats: a 360 degree scan's count * angle_increment may exceed two_pi by its rounding.
inline bool valid_geometry(const ScanGeometry& g) {
  return g.count > 0 && std::isfinite(g.angle_min) && std::isfinite(g.angle_increment) && g.angle_increment > 0 &&
         static_cast<double>(g.count) * static_cast<double>(g.angle_increment) <= two_pi * (1.0 + 1e-6);
}

inline std::size_t beam_count(const ScanGeometry& g) { return g.count > 0 ? static_cast<std::size_t>(g.count) : 0; }

// The errors that more than one function returns.
inline Status null_pointer() { return Status::error(StatusCode::bad_argument, "null buffer pointer"); }
inline Status output_too_small() {
  return Status::error(StatusCode::bad_argument, "output buffer smaller than the beam count");
}
inline Status bad_scan_geometry() { return Status::error(StatusCode::bad_scan_geometry, "bad scan geometry"); }

// Beam index for a bearing, or beam_count when the bearing falls outside the scan's field of view.
inline std::size_t beam_of_bearing(double bearing, const ScanGeometry& g, bool ring) {
  const double angle_min = g.angle_min, angle_increment = g.angle_increment;
  const std::size_t n = beam_count(g);
  double rel = bearing - angle_min + 0.5 * angle_increment;  // shift so that floor() centres bins
  rel = std::fmod(rel, two_pi);
  if (rel < 0) rel += two_pi;
  const double k = std::floor(rel / angle_increment);
  if (ring) {
    const auto wrapped = static_cast<std::size_t>(k) % n;  // last bin wraps onto beam 0
    return wrapped;
  }
  if (k < 0 || k >= static_cast<double>(n)) return n;
  return static_cast<std::size_t>(k);
}

}  // namespace detail

namespace detail {
inline Status check_camera(const DepthImage& image, const DepthCamera& camera) {
  if (image.depth == nullptr) return null_pointer();
  if (image.width == 0 || image.height == 0 ||
      (image.row_stride != 0 && image.row_stride < image.width))
    return Status::error(StatusCode::bad_image_size, "bad depth image size or row stride");
  const PinholeIntrinsics& k = camera.intrinsics;
  if (!(k.fx > 0) || !(k.fy > 0) || !std::isfinite(k.fx) || !std::isfinite(k.fy) ||
      !std::isfinite(k.cx) || !std::isfinite(k.cy))
    return Status::error(StatusCode::bad_intrinsics, "bad camera intrinsics");
  const CameraMount& m = camera.mount;
  if (!std::isfinite(m.height) || !std::isfinite(m.pitch) || !std::isfinite(m.yaw) ||
      !std::isfinite(m.x) || !std::isfinite(m.y) || std::isnan(camera.limits.min_depth) ||
      std::isnan(camera.limits.max_depth))
    return Status::error(StatusCode::bad_camera_pose, "bad camera mount or depth limits");
  return Status::success();
}

// Every valid pixel (depth within the camera's limits) lifted into the laser frame: visit(x, y, z),
// x forward, y left, z above the floor [m]. Inputs already checked.
template <class Visit>
void for_each_point(const DepthImage& image, const DepthCamera& camera, Visit&& visit) {
  const PinholeIntrinsics& k = camera.intrinsics;
  const CameraMount& m = camera.mount;
  const double cp = std::cos(m.pitch), sp = std::sin(m.pitch);
  const double cyaw = std::cos(m.yaw), syaw = std::sin(m.yaw);
  const std::size_t stride = image.row_stride == 0 ? image.width : image.row_stride;
  for (std::size_t v = 0; v < image.height; ++v) {
    const float* row = image.depth + v * stride;
    const double ray_down = (static_cast<double>(v) - k.cy) / k.fy;  // optical y per unit depth
    for (std::size_t u = 0; u < image.width; ++u) {
      const double d = row[u];
      if (!(d > 0) || !std::isfinite(d) || d < camera.limits.min_depth || d > camera.limits.max_depth)
        continue;
      const double ray_right = (static_cast<double>(u) - k.cx) / k.fx;
      // Optical (right, down, forward) -> camera body (forward, left, up).
      const double bx = d, by = -ray_right * d, bz = -ray_down * d;
      // Pitch about +y (positive looks down), then yaw about +z, then mount offset.
      const double px = bx * cp + bz * sp;
      const double pz = -bx * sp + bz * cp + m.height;
      const double qx = px * cyaw - by * syaw + m.x;
      const double qy = px * syaw + by * cyaw + m.y;
      visit(qx, qy, pz);
    }
  }
}
}  // namespace detail

// Every valid pixel of `image` as a 3D point in the laser frame: visit(x, y, z) with x forward,
// y left, z above the floor [m] (floor points included; e.g. to build a map over many frames).
template <class Visit>
Status lift_depth_image(const DepthImage& image, const DepthCamera& camera, Visit&& visit) {
  const Status s = detail::check_camera(image, camera);
  if (s) detail::for_each_point(image, camera, visit);
  return s;
}

// Projects `image` into `camera_ranges` (beam_count entries): planar distance from the laser
// origin to the closest kept point in each beam, or NaN where the camera gave no point there
// (outside its field of view, or nothing within its depth window and height band).
// `points_per_beam` (optional, may be null) receives how many points each beam kept.
inline Status project_depth_to_scan(const DepthImage& image, const DepthCamera& camera,
                                    const ScanGeometry& geometry, const HeightBand& band,
                                    float* camera_ranges, std::size_t camera_ranges_size,
                                    std::uint32_t* points_per_beam = nullptr,
                                    std::size_t points_per_beam_size = 0) {
  if (image.depth == nullptr || camera_ranges == nullptr) return detail::null_pointer();
  if (const Status s = detail::check_camera(image, camera); !s) return s;
  if (!detail::valid_geometry(geometry)) return detail::bad_scan_geometry();
  if (!(band.eps <= band.robot_height) || std::isnan(band.eps))
    return Status::error(StatusCode::bad_height_band, "bad height band (need eps <= robot_height)");
  const std::size_t n = detail::beam_count(geometry);
  if (camera_ranges_size < n) return detail::output_too_small();
  if (points_per_beam != nullptr && points_per_beam_size < n) return detail::output_too_small();

  const float no_point = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < n; ++i) {
    camera_ranges[i] = no_point;
    if (points_per_beam != nullptr) points_per_beam[i] = 0;
  }
  const double increment = geometry.angle_increment;
  const bool ring = static_cast<double>(n) * increment >= detail::two_pi - 0.5 * increment;
  detail::for_each_point(image, camera, [&](double qx, double qy, double pz) {
    if (pz < band.eps || pz > band.robot_height) return;
    const std::size_t beam = detail::beam_of_bearing(std::atan2(qy, qx), geometry, ring);
    if (beam >= n) return;
    const float r = static_cast<float>(std::hypot(qx, qy));
    // NaN marks "no point yet": the comparison below is false for it, so test explicitly.
    if (std::isnan(camera_ranges[beam]) || r < camera_ranges[beam]) camera_ranges[beam] = r;
    if (points_per_beam != nullptr) ++points_per_beam[beam];
  });
  return Status::success();
}

// One beam of the paper's eq. 2, y = min(x, y_c), extended to the special values a real scan has:
// where the camera has no point (NaN) the laser reading is kept as it is (NaN, +inf, -inf or a
// range); where the laser has no usable reading (NaN dropout or +inf no-return) the camera's
// point is taken; -inf ("too close", REP 117) stays -inf.
inline float fuse_beam(float laser, float camera) {
  if (std::isnan(camera)) return laser;
  if (std::isnan(laser)) return camera;
  return camera < laser ? camera : laser;
}

// Per-beam fusion over whole scans. `fused` may alias `laser_ranges` or `camera_ranges`.
inline Status fuse_min(const float* laser_ranges, const float* camera_ranges,
                       std::size_t beam_count, float* fused, std::size_t fused_size) {
  if (laser_ranges == nullptr || camera_ranges == nullptr || fused == nullptr)
    return detail::null_pointer();
  if (fused_size < beam_count) return detail::output_too_small();
  for (std::size_t i = 0; i < beam_count; ++i) fused[i] = fuse_beam(laser_ranges[i], camera_ranges[i]);
  return Status::success();
}

// The whole pipeline for a laser scan and a depth image taken at the same moment:
// `camera_ranges` receives the 1D projection (beam_count entries, NaN = no camera point) and
// `truth` the fused ground truth min(laser, camera). `truth` may alias `laser_ranges`.
inline Status ground_truth_from_depth(const DepthImage& image, const DepthCamera& camera,
                                      const ScanGeometry& geometry, const HeightBand& band,
                                      const float* laser_ranges, std::size_t laser_count,
                                      float* camera_ranges, std::size_t camera_ranges_size,
                                      float* truth, std::size_t truth_size) {
  if (laser_ranges == nullptr || truth == nullptr) return detail::null_pointer();
  if (laser_count != detail::beam_count(geometry)) return detail::bad_scan_geometry();
  const Status projected =
      project_depth_to_scan(image, camera, geometry, band, camera_ranges, camera_ranges_size);
  if (!projected) return projected;
  return fuse_min(laser_ranges, camera_ranges, detail::beam_count(geometry), truth, truth_size);
}

}  // namespace hallucinate::groundtruth

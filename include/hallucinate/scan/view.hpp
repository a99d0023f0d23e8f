// ScanView: the fields of a sensor_msgs/LaserScan over ranges someone else owns (no copy, no ROS).
#pragma once

#include <cmath>
#include <cstddef>
#include <type_traits>

namespace hallucinate::scan {

// Where one laser's beams point and what it can measure: a LaserScan without its data.
struct ScanGeometry {
  float angle_min = 0;        // [rad] first beam; counter-clockwise about +z, 0 along +x
  float angle_max = 0;        // [rad] last beam
  float angle_increment = 0;  // [rad] from one beam to the next (negative: clockwise)
  float range_min = 0;        // [m] readings below are "too close"
  float range_max = 0;        // [m] readings at or above are "no return"
  int count = 0;              // beams

  double angle(int beam) const noexcept { return double(angle_min) + double(beam) * double(angle_increment); }
};

// Two geometries whose beams point the same way and measure the same ranges.
inline bool same_beams(const ScanGeometry& a, const ScanGeometry& b) noexcept {
  return a.count == b.count && a.angle_min == b.angle_min && a.angle_increment == b.angle_increment &&
         a.angle_max == b.angle_max && a.range_min == b.range_min && a.range_max == b.range_max;
}

// A laser scan as sensor_msgs/LaserScan (ROS 1 and ROS 2) lays it out; R is the range type.
template <class R = float>
struct ScanView {
  float angle_min = 0;
  float angle_max = 0;
  float angle_increment = 0;
  float time_increment = 0;  // [s] between beams; carried, not used
  float scan_time = 0;       // [s] between scans; carried, not used
  float range_min = 0;
  float range_max = 0;
  const R* ranges = nullptr;  // count readings in metres; NaN, +-inf and sentinels allowed
  int count = 0;
  const R* intensities = nullptr;  // may be null; carried, not used
  int intensity_count = 0;

  ScanGeometry geometry() const noexcept {
    return {angle_min, angle_max, angle_increment, range_min, range_max, count};
  }
};

// A view of any message with the LaserScan member names (sensor_msgs::LaserScan,
// sensor_msgs::msg::LaserScan, a driver's struct): the ranges are referenced, not copied.
template <class Msg>
auto view_of(const Msg& msg) noexcept {
  using R = std::remove_cv_t<std::remove_reference_t<decltype(*msg.ranges.data())>>;
  ScanView<R> v;
  v.angle_min = static_cast<float>(msg.angle_min);
  v.angle_max = static_cast<float>(msg.angle_max);
  v.angle_increment = static_cast<float>(msg.angle_increment);
  v.time_increment = static_cast<float>(msg.time_increment);
  v.scan_time = static_cast<float>(msg.scan_time);
  v.range_min = static_cast<float>(msg.range_min);
  v.range_max = static_cast<float>(msg.range_max);
  v.ranges = msg.ranges.data();
  v.count = static_cast<int>(msg.ranges.size());
  v.intensities = msg.intensities.empty() ? nullptr : msg.intensities.data();
  v.intensity_count = static_cast<int>(msg.intensities.size());
  return v;
}

// A view of a bare buffer with a known geometry (a driver's array, a parsed log line).
template <class R>
ScanView<R> view_of(const ScanGeometry& g, const R* ranges) noexcept {
  ScanView<R> v;
  v.angle_min = g.angle_min;
  v.angle_max = g.angle_max;
  v.angle_increment = g.angle_increment;
  v.range_min = g.range_min;
  v.range_max = g.range_max;
  v.ranges = ranges;
  v.count = g.count;
  return v;
}

}  // namespace hallucinate::scan

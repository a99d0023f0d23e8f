// Test helpers for the scan front end: a laser's geometry from its beam count and angles in degrees,
// and a reproducible random scan.
#pragma once

#include <random>
#include <vector>

#include <hallucinate/scan/grid.hpp>
#include <hallucinate/scan/view.hpp>

namespace hallucinate::test {

// `count` beams `increment_deg` apart from `first_deg`, measuring [range_min, range_max]; angle_max
// is the last beam's angle, computed in double as a driver does.
inline scan::ScanGeometry laser(int count, double increment_deg, double first_deg, float range_min = 0.05f,
                                float range_max = 29.5f) {
  scan::ScanGeometry g;
  g.count = count;
  g.angle_min = static_cast<float>(first_deg * scan::degrees);
  g.angle_increment = static_cast<float>(increment_deg * scan::degrees);
  g.angle_max = static_cast<float>((first_deg + (count - 1) * increment_deg) * scan::degrees);
  g.range_min = range_min;
  g.range_max = range_max;
  return g;
}

// `count` ranges drawn uniformly from [lo, hi) by a generator seeded with `seed`.
inline std::vector<float> random_ranges(int count, unsigned seed, float lo, float hi) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> r(lo, hi);
  std::vector<float> v(static_cast<std::size_t>(count));
  for (float& x : v) x = r(rng);
  return v;
}

}  // namespace hallucinate::test

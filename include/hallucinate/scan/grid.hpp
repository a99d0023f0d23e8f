// The model's beam grid (training resolution, a sector or a 360 degree ring) and which grid beams
// each laser beam overlaps: the one rule used for resampling both ways, taking the minimum.
#pragma once

#include <cmath>

#include "../numbers.hpp"

namespace hallucinate::scan {

using hallucinate::pi;
constexpr double degrees = pi / 180.0;

// Grid beams [first, first + count) (modulo beams in a ring) that one laser beam overlaps.
struct BeamSpan {
  int first = 0;
  int count = 0;
};

// `beams` grid beams at `increment` from `start`; beam j covers [start + (j - 1/2) inc, start + (j + 1/2) inc].
struct Grid {
  double start = 0;
  double increment = 0.5 * degrees;
  int beams = 0;
  bool ring = false;

  // Overlaps shorter than this fraction of a grid beam are rounding, not coverage: beams that merely
  // touch (a 0.5 deg laser on the 0.5 deg grid) map one to one.
  static constexpr double touch = 1e-3;

  // The grid beams the angular interval [angle - width/2, angle + width/2] overlaps.
  BeamSpan span(double angle, double width) const noexcept {
    double rel = angle - start;
    if (ring) rel -= 2.0 * pi * std::floor(rel / (2.0 * pi));  // into [0, 2 pi)
    const double lo = clamp((rel - 0.5 * width) / increment), hi = clamp((rel + 0.5 * width) / increment);
    int first = static_cast<int>(std::floor(lo - 0.5 + touch)) + 1;
    int last = static_cast<int>(std::ceil(hi + 0.5 - touch)) - 1;
    if (ring) {
      int count = last - first + 1;
      count = count < 0 ? 0 : (count > beams ? beams : count);  // a beam wider than the whole ring
      first %= beams;
      if (first < 0) first += beams;
      return {first, count};
    }
    if (first < 0) first = 0;
    if (last > beams - 1) last = beams - 1;
    return {first, last >= first ? last - first + 1 : 0};
  }

 private:
  // Keeps the int conversions defined whatever angles a caller passed.
  static double clamp(double u) noexcept { return u != u ? 0.0 : (u > 1e8 ? 1e8 : (u < -1e8 ? -1e8 : u)); }
};

}  // namespace hallucinate::scan

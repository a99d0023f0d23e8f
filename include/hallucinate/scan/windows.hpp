// WindowPlan: overlapping windows of N beams that cover a sector or wrap around a ring, and the
// blend weights that hide window borders (where the network sees zero padding, not the scene).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

#include "../status.hpp"
#include "grid.hpp"

namespace hallucinate::scan {

template <class T, int N, int MaxBeams>
struct WindowPlan {
  int count = 0;        // windows
  int grid_beams = 0;   // M, the beams the windows cover
  int overlap = 0;      // the requested overlap; actual overlaps are at least this
  bool ring = false;
  bool aligned = false;  // starts on the lattice
  std::array<int, MaxBeams> start{};           // first grid beam of each window (a ring wraps)
  std::array<T, N> weight{};                   // blend weight of window beam t, > 0 everywhere
  std::array<T, MaxBeams> inverse_weight_sum{};  // 1 / (sum of the weights landing on grid beam j)

  // `lattice` > 1 puts window starts on its multiples where the overlap allows: a strided network
  // is shift-equivariant only by its total stride, so windows in phase agree where they overlap.
  Status plan(int beams, bool wraps, int requested_overlap, int lattice = 1) noexcept {
    if (beams < N)
      return Status::error(StatusCode::bad_argument,
                           "the scan spans %d beams at the model's resolution, fewer than one window of %d: "
                           "the network needs a wider field of view (or a 360 degree ring)",
                           beams, N);
    if (beams > MaxBeams)
      return Status::error(StatusCode::bad_argument, "%d grid beams exceed the capacity MaxBeams = %d", beams,
                           MaxBeams);
    if (requested_overlap < 0 || requested_overlap >= N)
      return Status::error(StatusCode::bad_argument, "window overlap %d beams: must be in [0, %d)",
                           requested_overlap, N);
    if (lattice < 1) return Status::error(StatusCode::bad_argument, "window lattice %d: must be >= 1", lattice);
    grid_beams = beams;
    ring = wraps;
    overlap = requested_overlap;
    const int stride = N - overlap;
    const int steps = stride / lattice;  // lattice units per window step; 0: the lattice is too coarse
    aligned = lattice > 1 && steps > 0 && (!ring || beams % lattice == 0);
    if (ring) {
      // As many windows as the stride needs, spread evenly round the ring (the last continues into the first).
      const int units = aligned ? beams / lattice : beams;
      const int step = aligned ? steps : stride;
      const int unit = aligned ? lattice : 1;
      count = (units + step - 1) / step;
      for (int w = 0; w < count; ++w)
        start[idx(w)] = unit * static_cast<int>((static_cast<long long>(w) * units) / count);
    } else if (beams == N) {
      count = 1;
      start[0] = 0;
    } else if (aligned) {
      // On the lattice from beam 0; the last window ends at the last beam, wherever that falls.
      const int span = beams - N, step = steps * lattice;
      count = 1 + (span + step - 1) / step;
      for (int w = 0; w < count - 1; ++w) start[idx(w)] = w * step;
      start[idx(count - 1)] = span;
    } else {
      // First window at beam 0, last ending at the last beam, the others evenly between.
      const int span = beams - N;
      count = 1 + (span + stride - 1) / stride;
      for (int w = 0; w < count; ++w)
        start[idx(w)] = static_cast<int>((static_cast<long long>(w) * span + (count - 1) / 2) / (count - 1));
    }
    // Raised-cosine ramps over the overlap: a border beam weighs almost nothing, so the neighbouring
    // window's interior dominates there; with evenly spaced windows the weights sum to about 1.
    for (int t = 0; t < N; ++t) {
      const double edge = double(t < N - 1 - t ? t : N - 1 - t) + 0.5;
      const double s = overlap > 0 && edge < overlap ? std::sin(0.5 * pi * edge / overlap) : 1.0;
      weight[idx(t)] = static_cast<T>(s * s);
    }
    std::array<double, MaxBeams> sum{};
    for (int w = 0; w < count; ++w)
      for (int t = 0; t < N; ++t) sum[idx(beam(w, t))] += double(weight[idx(t)]);
    for (int j = 0; j < beams; ++j) inverse_weight_sum[idx(j)] = static_cast<T>(1.0 / sum[idx(j)]);
    return Status::success();
  }

  // The grid beam that beam t of window w reads.
  int beam(int w, int t) const noexcept {
    const int j = start[idx(w)] + t;
    return j < grid_beams ? j : j - grid_beams;
  }

  // Whether grid beam j is the first or last beam of some window (where a seam would be).
  bool at_border(int j) const noexcept {
    bool hit = false;
    for (int w = 0; w < count; ++w) hit = hit || beam(w, 0) == j || beam(w, N - 1) == j;
    return hit;
  }

  static constexpr std::size_t idx(int i) noexcept { return static_cast<std::size_t>(i); }
};

}  // namespace hallucinate::scan

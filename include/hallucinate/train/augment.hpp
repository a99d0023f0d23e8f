// Shuffling and the paper's augmentations, from counter-based random numbers: the numbers for
// (seed, epoch, position in the epoch) never depend on the thread count or on where a run was
// resumed, so a resumed run continues exactly as an uninterrupted one.
#pragma once

#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include "../numbers.hpp"

namespace hallucinate::train {

__extension__ typedef unsigned __int128 wide;  // GCC and Clang on 64-bit targets

// SplitMix64: a small, well-mixed generator; also the hash that derives one stream per use.
struct Random {
  std::uint64_t state;
  explicit Random(std::uint64_t seed) : state(seed) {}
  Random(std::uint64_t seed, std::uint64_t a, std::uint64_t b) : state(mix(mix(seed ^ 0x6a09e667f3bcc908ull) ^ a) ^ b) {}
  static std::uint64_t mix(std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  std::uint64_t next() { return mix(state++); }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  // Unbiased integer in [0, n): multiply-shift with rejection.
  std::uint64_t below(std::uint64_t n) {
    while (true) {
      const std::uint64_t r = next();
      const wide m = static_cast<wide>(r) * n;
      const std::uint64_t low = static_cast<std::uint64_t>(m);
      if (low >= (0 - n) % n) return static_cast<std::uint64_t>(m >> 64);
    }
  }
  // Two independent standard normals (Box-Muller).
  void normal_pair(double out[2]) {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    out[0] = r * std::cos(two_pi * u2);
    out[1] = r * std::sin(two_pi * u2);
  }
};

// The order in which epoch `epoch` visits the `count` training pairs (Fisher-Yates).
inline std::vector<int> epoch_order(int count, std::uint64_t seed, int epoch) {
  std::vector<int> order(static_cast<std::size_t>(count));
  std::iota(order.begin(), order.end(), 0);
  Random r(seed, 1, static_cast<std::uint64_t>(epoch));
  for (int i = count - 1; i > 0; --i) std::swap(order[i], order[r.below(static_cast<std::uint64_t>(i) + 1)]);
  return order;
}

struct Augmentation {
  bool flip = true;             // mirror x and y together with probability 0.5 (the scan seen the other way)
  double noise_metres = 0.02;   // Gaussian noise on the input only, sigma in metres (paper: 0.02 m)
  double max_range = 30.0;
};

// One training pair as the network sees it in epoch `epoch` at position `position`: x_out is the
// (maybe mirrored) scan plus noise, clamped to [0, 1] as the run-time front end would clamp it.
template <class T>
void augment(const T* x, const T* y, int beams, const Augmentation& a, std::uint64_t seed, int epoch, int position,
             T* x_out, T* y_out) {
  Random r(seed, 2 + static_cast<std::uint64_t>(epoch), static_cast<std::uint64_t>(position));
  const bool mirror = a.flip && r.uniform() < 0.5;
  const double sigma = a.noise_metres / a.max_range;
  double pair[2] = {0.0, 0.0};
  for (int i = 0; i < beams; ++i) {
    const int from = mirror ? beams - 1 - i : i;
    double v = x[from];
    if (sigma > 0) {
      if (i % 2 == 0) r.normal_pair(pair);
      v += sigma * pair[i % 2];
      v = v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v);
    }
    x_out[i] = static_cast<T>(v);
    y_out[i] = y[from];
  }
}

}  // namespace hallucinate::train

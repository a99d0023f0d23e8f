// This machine's single-core FMA peak, measured by a kernel of independent vector FMAs at the widest
// width the compiler targets: the yardstick for every efficiency counter in the suite.
#pragma once

#include <chrono>

#include <benchmark/benchmark.h>
#include <hallucinate/layers/simd.hpp>

namespace hallucinate::bench {

// GFLOP/s of `rounds` x (accumulators x lanes) FMAs, two FLOPs each.
inline double fma_gflops(long rounds) {
  using V = simd::vec<float>;
  constexpr int accumulators = simd::registers - 4;  // enough to hide FMA latency, no spills
  V acc[accumulators];
  for (int a = 0; a < accumulators; ++a) acc[a] = simd::broadcast(0.01f * static_cast<float>(a + 1));
  const V m = simd::broadcast(0.999999f), c = simd::broadcast(1e-7f);
  const auto start = std::chrono::steady_clock::now();
  for (long r = 0; r < rounds; ++r) {
#pragma GCC unroll 32
    for (int a = 0; a < accumulators; ++a) acc[a] = acc[a] * m + c;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  float sink = 0;
  for (int a = 0; a < accumulators; ++a) sink += acc[a][0];
  benchmark::DoNotOptimize(sink);
  return 2.0 * accumulators * simd::lanes<float> * static_cast<double>(rounds) / seconds * 1e-9;
}

// Best of several short runs (the machine is shared: the best run is the one nothing interrupted).
inline double measured_peak_gflops() {
  static const double peak = [] {
    double best = 0;
    for (int i = 0; i < 20; ++i) {
      const double g = fma_gflops(1 << 20);
      if (g > best) best = g;
    }
    return best;
  }();
  return peak;
}

}  // namespace hallucinate::bench

// This machine's single-core FMA peak, measured by a kernel of independent vector FMAs at the widest
// width the compiler targets (or at another width Wd, compiled for its instruction set by the
// caller: default_build.cpp): the yardstick for every efficiency counter in the suite.
#pragma once

#include <ctime>

#include <benchmark/benchmark.h>
#include <hallucinate/layers/simd.hpp>

namespace hallucinate::bench {

// This thread's CPU seconds: on a shared machine, time other processes take is not ours.
inline double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// GFLOP/s of `rounds` x (accumulators x lanes) FMAs, two FLOPs each.
template <class Wd = simd::native_width>
inline double fma_gflops(long rounds) {
  using V = simd::vec<float, Wd>;
  constexpr int accumulators = Wd::registers - 4;  // enough to hide FMA latency, no spills
  V acc[accumulators];
  for (int a = 0; a < accumulators; ++a) acc[a] = simd::broadcast<Wd>(0.01f * static_cast<float>(a + 1));
  const V m = simd::broadcast<Wd>(0.999999f), c = simd::broadcast<Wd>(1e-7f);
  const double start = cpu_seconds();
  for (long r = 0; r < rounds; ++r) {
#pragma GCC unroll 32
    for (int a = 0; a < accumulators; ++a) acc[a] = acc[a] * m + c;
  }
  const double seconds = cpu_seconds() - start;
  float sink = 0;
  for (int a = 0; a < accumulators; ++a) sink += acc[a][0];
  benchmark::DoNotOptimize(sink);
  return 2.0 * accumulators * simd::lanes<float, Wd> * static_cast<double>(rounds) / seconds * 1e-9;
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

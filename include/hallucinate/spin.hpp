// What the threads that meet between layers (parallel.hpp) or BatchNorms (train/pool.hpp) spin on:
// a counter alone on its cache line, so that waiting on it never slows the line a neighbour writes,
// and the CPU's spin-wait hint between two looks at it.
#pragma once

#include <atomic>

namespace hallucinate {

struct alignas(64) CacheLineCounter {
  std::atomic<unsigned long> value{0};
};

inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  __asm__ __volatile__("yield");
#endif
}

}  // namespace hallucinate

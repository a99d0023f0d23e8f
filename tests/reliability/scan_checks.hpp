// The output promise of infer()/hallucinate(), and the documented input rule, written out
// independently of network.hpp so the tests (and the fuzz harness) can hold the code to them.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

namespace hallucinate::reliability {

// Every beam finite and in [0, limit].
inline bool outputs_in_range(const float* out, std::size_t n, float limit) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(out[i]) || !(out[i] >= 0.0f) || !(out[i] <= limit)) return false;
  return true;
}

// The contract's input rule for a scaled beam: NaN -> 1 (no return), >= 1 (and +inf) -> 1, below the
// smallest normal float (negative, -inf, denormal, zero) -> 0, anything else unchanged.
inline float documented_sanitise(float v) {
  if (std::isnan(v)) return 1.0f;
  if (v >= 1.0f) return 1.0f;
  if (v < std::numeric_limits<float>::min()) return 0.0f;
  return v;
}

inline bool same_bits(const float* a, const float* b, std::size_t n) {
  return std::memcmp(a, b, n * sizeof(float)) == 0;
}

// xorshift64*: reproducible pseudo-random bits without <random>'s implementation-defined engines.
struct Bits {
  std::uint64_t state;
  explicit Bits(std::uint64_t seed) : state(seed * 2685821657736338717ull + 1) {}
  std::uint64_t next() {
    state ^= state >> 12;
    state ^= state << 25;
    state ^= state >> 27;
    return state * 2685821657736338717ull;
  }
  float any_float() {  // any of the 2^32 bit patterns, NaNs and infinities included
    const std::uint32_t bits = static_cast<std::uint32_t>(next() >> 32);
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
  }
  float uniform() { return static_cast<float>(next() >> 40) / static_cast<float>(1 << 24); }  // [0, 1)
};

}  // namespace hallucinate::reliability

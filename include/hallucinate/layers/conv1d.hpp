// Conv1d with its BatchNorm folded in. Weights packed [kernel][in][out] (out contiguous); bias [out].
#pragma once

#include <array>
#include <cstddef>

#include "conv_kernel.hpp"

namespace hallucinate {

// LengthOut is PyTorch's for zero padding; a ring (ring.hpp) passes LengthIn / Stride and fills the
// margins with the rows from the other end instead of zeros.
template <class T, int In, int Out, int Kernel, int Stride, int Padding, int LengthIn,
          int LengthOut = (LengthIn + 2 * Padding - Kernel) / Stride + 1>
struct Conv1dLayer {
  static_assert(Kernel <= Phase::max_taps, "hallucinate: kernel larger than Phase::max_taps");
  static constexpr int in_channels = In;
  static constexpr int out_channels = Out;
  static constexpr int kernel = Kernel;
  static constexpr int stride = Stride;
  static constexpr int padding = Padding;
  static constexpr int length_in = LengthIn;
  static constexpr int length_out = LengthOut;
  static constexpr bool transposed = false;
  // Input rows read outside [0, length_in): they must exist and hold the padding.
  static constexpr int margin_left = Padding;
  static constexpr int last_row_read = (length_out - 1) * Stride + Kernel - 1 - Padding;
  static constexpr int margin_right = last_row_read > LengthIn - 1 ? last_row_read - (LengthIn - 1) : 0;

  // One phase: output t reads rows t * stride + k - padding.
  static constexpr int phase_count = 1, in_step = Stride, out_step = 1;
  static constexpr Phase phase(int) {
    Phase p;
    p.count = length_out;
    p.taps = Kernel;
    for (int k = 0; k < Kernel; ++k) {
      p.tap[k] = k;
      p.offset[k] = k - Padding;
    }
    return p;
  }

  alignas(64) std::array<T, static_cast<std::size_t>(Kernel) * In * Out> weight{};
  alignas(64) std::array<T, Out> bias{};

  // Where PyTorch's weight[o][i][k] lives in the packed array.
  static constexpr std::size_t packed_index(int o, int i, int k) noexcept {
    return (static_cast<std::size_t>(k) * In + static_cast<std::size_t>(i)) * Out + static_cast<std::size_t>(o);
  }
};

}  // namespace hallucinate

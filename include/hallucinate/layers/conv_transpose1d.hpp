// ConvTranspose1d with its BatchNorm folded in. Weights packed [kernel][in][out]; bias [out].
#pragma once

#include <array>
#include <cstddef>

#include "conv_kernel.hpp"

namespace hallucinate {

// LengthOut is PyTorch's; a ring (ring.hpp) passes LengthIn * Stride.
template <class T, int In, int Out, int Kernel, int Stride, int Padding, int OutputPadding, int LengthIn,
          int LengthOut = (LengthIn - 1) * Stride - 2 * Padding + (Kernel - 1) + OutputPadding + 1>
struct ConvTranspose1dLayer {
  static_assert(Kernel <= Phase::max_taps, "hallucinate: kernel larger than Phase::max_taps");
  static constexpr int in_channels = In;
  static constexpr int out_channels = Out;
  static constexpr int kernel = Kernel;
  static constexpr int stride = Stride;
  static constexpr int padding = Padding;
  static constexpr int output_padding = OutputPadding;
  static constexpr int length_in = LengthIn;
  static constexpr int length_out = LengthOut;
  static constexpr bool transposed = true;

  // Polyphase: outputs t = r + stride * u gather input rows u + (r + padding - k) / stride through the
  // taps k with (r + padding - k) divisible by the stride.
  static constexpr int phase_count = Stride, in_step = 1, out_step = Stride;
  static constexpr Phase phase(int r) {
    Phase p;
    p.first = r;
    p.count = length_out > r ? (length_out - r + Stride - 1) / Stride : 0;
    for (int k = 0; k < Kernel; ++k) {
      if ((r + Padding - k) % Stride != 0) continue;
      p.tap[p.taps] = k;
      p.offset[p.taps] = (r + Padding - k) / Stride;
      ++p.taps;
    }
    return p;
  }
  static constexpr int extreme_row(bool lowest) noexcept {
    int best = lowest ? LengthIn : -1;
    for (int r = 0; r < phase_count; ++r) {
      const Phase p = phase(r);
      if (p.count == 0) continue;
      for (int q = 0; q < p.taps; ++q) {
        const int row = lowest ? p.offset[q] : p.count - 1 + p.offset[q];
        if (lowest ? row < best : row > best) best = row;
      }
    }
    return best;
  }
  static constexpr int margin_left = extreme_row(true) < 0 ? -extreme_row(true) : 0;
  static constexpr int margin_right = extreme_row(false) > LengthIn - 1 ? extreme_row(false) - (LengthIn - 1) : 0;

  alignas(64) std::array<T, static_cast<std::size_t>(Kernel) * In * Out> weight{};
  alignas(64) std::array<T, Out> bias{};

  // Where PyTorch's weight[i][o][k] (ConvTranspose layout) lives in the packed array.
  static constexpr std::size_t packed_index(int o, int i, int k) noexcept {
    return (static_cast<std::size_t>(k) * In + static_cast<std::size_t>(i)) * Out + static_cast<std::size_t>(o);
  }
};

}  // namespace hallucinate

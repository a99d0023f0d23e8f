// Conv1d with its BatchNorm folded in. Weights packed [kernel][in][out] (out contiguous); bias [out].
#pragma once

#include <array>

namespace hallucinate {

template <class T, int In, int Out, int Kernel, int Stride, int Padding, int LengthIn>
struct Conv1dLayer {
  static constexpr int in_channels = In;
  static constexpr int out_channels = Out;
  static constexpr int kernel = Kernel;
  static constexpr int stride = Stride;
  static constexpr int padding = Padding;
  static constexpr int length_in = LengthIn;
  static constexpr int length_out = (LengthIn + 2 * Padding - Kernel) / Stride + 1;
  // Input rows read outside [0, length_in): they must exist and be zero.
  static constexpr int margin_left = Padding;
  static constexpr int last_row_read = (length_out - 1) * Stride + Kernel - 1 - Padding;
  static constexpr int margin_right = last_row_read > LengthIn - 1 ? last_row_read - (LengthIn - 1) : 0;
  static constexpr bool transposed = false;

  std::array<T, static_cast<std::size_t>(Kernel) * In * Out> weight{};
  std::array<T, Out> bias{};

  // Where PyTorch's weight[o][i][k] lives in the packed array.
  static constexpr std::size_t packed_index(int o, int i, int k) noexcept {
    return (static_cast<std::size_t>(k) * In + static_cast<std::size_t>(i)) * Out + static_cast<std::size_t>(o);
  }

  // x points at input row 0 (Activation::row(0)); store(t, acc) receives output row t's Out sums.
  template <class Store>
  void forward(const T* x, Store&& store) const noexcept {
    for (int t = 0; t < length_out; ++t) {
      T acc[Out];
      for (int o = 0; o < Out; ++o) acc[o] = bias[o];
      for (int k = 0; k < Kernel; ++k) {
        const T* xr = x + (t * Stride + k - Padding) * In;
        const T* w = weight.data() + static_cast<std::size_t>(k) * In * Out;
        for (int i = 0; i < In; ++i) {
          const T xi = xr[i];
          for (int o = 0; o < Out; ++o) acc[o] += xi * w[i * Out + o];
        }
      }
      store(t, acc);
    }
  }
};

}  // namespace hallucinate

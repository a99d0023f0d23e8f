// ConvTranspose1d with its BatchNorm folded in. Weights packed [kernel][in][out]; bias [out].
#pragma once

#include <array>

namespace hallucinate {

template <class T, int In, int Out, int Kernel, int Stride, int Padding, int OutputPadding, int LengthIn>
struct ConvTranspose1dLayer {
  static constexpr int in_channels = In;
  static constexpr int out_channels = Out;
  static constexpr int kernel = Kernel;
  static constexpr int stride = Stride;
  static constexpr int padding = Padding;
  static constexpr int output_padding = OutputPadding;
  static constexpr int length_in = LengthIn;
  static constexpr int length_out = (LengthIn - 1) * Stride - 2 * Padding + (Kernel - 1) + OutputPadding + 1;
  static constexpr bool transposed = true;

  // Output t gathers input s through tap k where s * stride + k - padding == t.
  static constexpr bool tap_hits(int t, int k) noexcept { return (t + Padding - k) % Stride == 0; }
  static constexpr int source(int t, int k) noexcept { return (t + Padding - k) / Stride; }
  static constexpr int extreme_source(bool lowest) noexcept {
    int best = lowest ? LengthIn : -1;
    for (int t = 0; t < length_out; ++t)
      for (int k = 0; k < Kernel; ++k)
        if (tap_hits(t, k)) {
          const int s = source(t, k);
          if (lowest ? s < best : s > best) best = s;
        }
    return best;
  }
  static constexpr int margin_left = extreme_source(true) < 0 ? -extreme_source(true) : 0;
  static constexpr int margin_right =
      extreme_source(false) > LengthIn - 1 ? extreme_source(false) - (LengthIn - 1) : 0;

  std::array<T, static_cast<std::size_t>(Kernel) * In * Out> weight{};
  std::array<T, Out> bias{};

  // Where PyTorch's weight[i][o][k] (ConvTranspose layout) lives in the packed array.
  static constexpr std::size_t packed_index(int o, int i, int k) noexcept {
    return (static_cast<std::size_t>(k) * In + static_cast<std::size_t>(i)) * Out + static_cast<std::size_t>(o);
  }

  template <class Store>
  void forward(const T* x, Store&& store) const noexcept {
    for (int t = 0; t < length_out; ++t) {
      T acc[Out];
      for (int o = 0; o < Out; ++o) acc[o] = bias[o];
      for (int k = 0; k < Kernel; ++k) {
        if (!tap_hits(t, k)) continue;  // depends on the position only, never on data
        const T* xr = x + source(t, k) * In;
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

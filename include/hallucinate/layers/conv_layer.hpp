// One convolution layer with its BatchNorm folded in, of either kind (Conv1d, ConvTranspose1d):
// the packed weights [kernel][in][out] (out contiguous) in the spec's storage (weight_storage.hpp),
// the bias [out], and the phases the kernel (conv_kernel.hpp) runs. Its lengths come from the layer table (a ring's differ from PyTorch's); its
// margins are the input rows it reads outside [0, length_in), which must exist and hold the padding.
#pragma once

#include <array>
#include <cstddef>

#include "conv_kernel.hpp"
#include "geometry.hpp"
#include "weight_storage.hpp"

namespace hallucinate {

template <LayerKind Kind, class T, int In, int Out, int Kernel, int Stride, int Padding, int LengthIn, int LengthOut,
          class Storage = T>
struct ConvLayer {
  static_assert(Kernel <= Phase::max_taps, "hallucinate: kernel larger than Phase::max_taps");
  static constexpr LayerKind kind = Kind;
  using storage = Storage;
  static constexpr bool transposed = Kind == LayerKind::conv_transpose1d;
  static constexpr int in_channels = In;
  static constexpr int out_channels = Out;
  static constexpr int kernel = Kernel;
  static constexpr int stride = Stride;
  static constexpr int padding = Padding;
  static constexpr int length_in = LengthIn;
  static constexpr int length_out = LengthOut;
  static constexpr Margins margins = layer_margins(Kind, Kernel, Stride, Padding, LengthIn, LengthOut);
  static constexpr int margin_left = margins.left, margin_right = margins.right;

  static constexpr int phase_count = layer_phase_count(Kind, Stride);
  static constexpr int in_step = layer_in_step(Kind, Stride), out_step = layer_out_step(Kind, Stride);
  static constexpr Phase phase(int p) { return layer_phase(Kind, p, Kernel, Stride, Padding, LengthOut); }

  alignas(64) stored_weights_t<Storage, T, static_cast<std::size_t>(Kernel) * In * Out, Out> weight{};
  alignas(64) std::array<T, Out> bias{};

  // Where PyTorch's weight element (o, i, k) lives in the packed array.
  static constexpr std::size_t packed_index(int o, int i, int k) noexcept {
    return (static_cast<std::size_t>(k) * In + static_cast<std::size_t>(i)) * Out + static_cast<std::size_t>(o);
  }
};

template <class T, int In, int Out, int Kernel, int Stride, int Padding, int LengthIn, int LengthOut>
using Conv1dLayer = ConvLayer<LayerKind::conv1d, T, In, Out, Kernel, Stride, Padding, LengthIn, LengthOut>;
template <class T, int In, int Out, int Kernel, int Stride, int Padding, int LengthIn, int LengthOut>
using ConvTranspose1dLayer =
    ConvLayer<LayerKind::conv_transpose1d, T, In, Out, Kernel, Stride, Padding, LengthIn, LengthOut>;

}  // namespace hallucinate

// The trainable (unfolded) network: convolution weights and biases, BatchNorm scale and shift, and
// the BatchNorm running statistics, as PyTorch keeps them before any folding. Trainable numbers live
// in one flat array so that Adam, gradient sums and copies are single loops.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "../spec.hpp"

namespace hallucinate::train {

// Shapes of layer l as the trainer sees them, from the spec's layer table. Activation buffers carry
// zero margin rows where a convolution reads past the beams (its zero padding) or a transposed
// convolution writes past them.
template <class S, int l>
struct Geometry {
  static constexpr LayerDescription layer = S::layer(l);
  static constexpr int index = l;
  static constexpr bool transposed = layer.transposed();
  static constexpr int in = layer.in_channels;
  static constexpr int out = layer.out_channels;
  static constexpr int kernel = layer.kernel;
  static constexpr int stride = layer.stride;
  static constexpr int padding = layer.padding;
  static constexpr int length_in = layer.length_in;
  static constexpr int length_out = layer.length_out;
  static constexpr int skip_source = layer.skip_source;
  static constexpr int weights = in * out * kernel;

  // Input margins (read by a Conv1d window at the ends).
  static constexpr int in_left = transposed ? 0 : layer.margins.left;
  static constexpr int in_right = transposed ? 0 : layer.margins.right;
  // Output margins (written by a ConvTranspose1d window at the ends, then dropped).
  static constexpr int convt_last_write = (length_in - 1) * stride + kernel - 1 - padding;
  static constexpr int out_left = transposed ? padding : 0;
  static constexpr int out_right =
      transposed ? (convt_last_write > length_out - 1 ? convt_last_write - (length_out - 1) : 0) : 0;
  static constexpr int in_rows = in_left + length_in + in_right;
  static constexpr int out_rows = out_left + length_out + out_right;

  // Trainer layout of the weights. Conv1d: [k][i][o], a window of K input rows times the matrix
  // gives the output row. ConvTranspose1d: [i][k][o], an input row times the matrix gives a
  // window of K output rows.
  static constexpr std::size_t trainer_index(int o, int i, int k) noexcept {
    return transposed ? (static_cast<std::size_t>(i) * kernel + k) * out + o
                      : (static_cast<std::size_t>(k) * in + i) * out + o;
  }
  // PyTorch layout: Conv1d weight [out, in, k]; ConvTranspose1d weight [in, out, k].
  static constexpr std::size_t torch_index(int o, int i, int k) noexcept { return layer.torch_index(o, i, k); }
};

// Where each trainable tensor of layer l starts in the flat array.
template <class S>
struct Layout {
  struct Entry {
    std::size_t weight, bias, bn_weight, bn_bias;
  };
  static constexpr std::array<Entry, S::layers> entries() {
    std::array<Entry, S::layers> e{};
    std::size_t at = 0;
    constexpr auto table = S::layer_table();
    for (int l = 0; l < S::layers; ++l) {
      const std::size_t w = static_cast<std::size_t>(table[std::size_t(l)].weights());
      const std::size_t c = static_cast<std::size_t>(table[std::size_t(l)].out_channels);
      e[static_cast<std::size_t>(l)] = {at, at + w, at + w + c, at + w + 2 * c};
      at += w + 3 * c;
    }
    return e;
  }
  static constexpr std::size_t total() {
    std::size_t at = 0;
    for (const LayerDescription& d : S::layer_table())
      at += static_cast<std::size_t>(d.weights()) + 3 * static_cast<std::size_t>(d.out_channels);
    return at;
  }
  static constexpr std::size_t channels_offset(int l) {
    std::size_t at = 0;
    constexpr auto table = S::layer_table();
    for (int j = 0; j < l; ++j) at += static_cast<std::size_t>(table[std::size_t(j)].out_channels);
    return at;
  }
  static constexpr std::size_t channels_total() { return channels_offset(S::layers); }
  static constexpr Entry entry(int l) { return entries()[static_cast<std::size_t>(l)]; }
};

template <class S>
struct Parameters {
  using T = typename S::scalar;
  using layout = Layout<S>;
  std::vector<T> values = std::vector<T>(layout::total(), T(0));  // trainable, flat
  std::vector<T> running_mean = std::vector<T>(layout::channels_total(), T(0));
  std::vector<T> running_var = std::vector<T>(layout::channels_total(), T(1));
  long long batches_tracked = 0;  // PyTorch's num_batches_tracked (the same for every layer)

  T* weight(int l) { return values.data() + layout::entry(l).weight; }
  T* bias(int l) { return values.data() + layout::entry(l).bias; }
  T* bn_weight(int l) { return values.data() + layout::entry(l).bn_weight; }
  T* bn_bias(int l) { return values.data() + layout::entry(l).bn_bias; }
  const T* weight(int l) const { return values.data() + layout::entry(l).weight; }
  const T* bias(int l) const { return values.data() + layout::entry(l).bias; }
  const T* bn_weight(int l) const { return values.data() + layout::entry(l).bn_weight; }
  const T* bn_bias(int l) const { return values.data() + layout::entry(l).bn_bias; }
  T* mean(int l) { return running_mean.data() + layout::channels_offset(l); }
  T* var(int l) { return running_var.data() + layout::channels_offset(l); }
  const T* mean(int l) const { return running_mean.data() + layout::channels_offset(l); }
  const T* var(int l) const { return running_var.data() + layout::channels_offset(l); }
};

}  // namespace hallucinate::train

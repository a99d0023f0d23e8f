// How a layer of each kind maps input rows to output rows, as constexpr functions of its numbers:
// the output length, the phases the kernel runs, and the input rows it reads outside [0, length_in).
// The layer table (spec.hpp), the layer type (conv_layer.hpp) and the split planner (split.hpp) all
// read these, so a new layer kind adds its formulas here once.
#pragma once

namespace hallucinate {

enum class LayerKind { conv1d, conv_transpose1d };

// Zero padding at a window's two ends (PyTorch's), or a circle with no ends (ring.hpp).
enum class Boundary { zero_padding, circular };

constexpr int floor_div(int a, int b) noexcept { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// One phase of a layer: outputs t = first + out_step * u (u < count) each sum taps q over input rows
// u * in_step + offset[q], with kernel index tap[q] (conv_kernel.hpp runs them).
struct Phase {
  static constexpr int max_taps = 32;
  int first = 0, count = 0, taps = 0;
  int tap[max_taps] = {};     // kernel index k
  int offset[max_taps] = {};  // input row of u = 0
};

// Input rows a layer reads before row 0 (left) and after row length_in - 1 (right): its activation
// carries that many margin rows (zeros, or in a ring the rows across the seam).
struct Margins {
  int left = 0, right = 0;
};

// The number of output rows: PyTorch's formulas for zero padding; a circle of n rows gives n / stride
// (Conv1d) or n * stride (ConvTranspose1d) rows.
constexpr int layer_length_out(LayerKind kind, Boundary boundary, int length_in, int kernel, int stride,
                               int padding, int output_padding) noexcept {
  if (boundary == Boundary::circular)
    return kind == LayerKind::conv1d ? length_in / stride : length_in * stride;
  return kind == LayerKind::conv1d
             ? floor_div(length_in + 2 * padding - kernel, stride) + 1
             : (length_in - 1) * stride - 2 * padding + (kernel - 1) + output_padding + 1;
}

// Conv1d: one phase, output t reads rows t * stride + k - padding.
constexpr Phase conv1d_phase(int kernel, int padding, int length_out) noexcept {
  Phase p;
  p.count = length_out;
  p.taps = kernel;
  for (int k = 0; k < kernel; ++k) {
    p.tap[k] = k;
    p.offset[k] = k - padding;
  }
  return p;
}
constexpr Margins conv1d_margins(int kernel, int stride, int padding, int length_in, int length_out) noexcept {
  const int last_row_read = (length_out - 1) * stride + kernel - 1 - padding;
  return {padding, last_row_read > length_in - 1 ? last_row_read - (length_in - 1) : 0};
}

// ConvTranspose1d, polyphase: outputs t = r + stride * u gather input rows u + (r + padding - k) /
// stride through the taps k with (r + padding - k) divisible by the stride.
constexpr Phase conv_transpose1d_phase(int r, int kernel, int stride, int padding, int length_out) noexcept {
  Phase p;
  p.first = r;
  p.count = length_out > r ? (length_out - r + stride - 1) / stride : 0;
  for (int k = 0; k < kernel; ++k) {
    if ((r + padding - k) % stride != 0) continue;
    p.tap[p.taps] = k;
    p.offset[p.taps] = (r + padding - k) / stride;
    ++p.taps;
  }
  return p;
}
constexpr Margins conv_transpose1d_margins(int kernel, int stride, int padding, int length_in,
                                           int length_out) noexcept {
  int lowest = length_in, highest = -1;
  for (int r = 0; r < stride; ++r) {
    const Phase p = conv_transpose1d_phase(r, kernel, stride, padding, length_out);
    if (p.count == 0) continue;
    for (int q = 0; q < p.taps; ++q) {
      if (p.offset[q] < lowest) lowest = p.offset[q];
      if (p.count - 1 + p.offset[q] > highest) highest = p.count - 1 + p.offset[q];
    }
  }
  return {lowest < 0 ? -lowest : 0, highest > length_in - 1 ? highest - (length_in - 1) : 0};
}

// A layer run over only rows [in_lo, ..] of its input to give rows [out_lo, ..] of its output (a part
// of a split inference, split.hpp) is the same layer with its padding shifted to where its rows begin:
// conv output t reads t * stride + k - padding, transposed-conv output t reads (t + padding - k) / stride.
constexpr int layer_frame_padding(LayerKind kind, int padding, int stride, int in_lo, int out_lo) noexcept {
  return kind == LayerKind::conv1d ? padding + in_lo - stride * out_lo : padding + out_lo - stride * in_lo;
}

// The same for a layer of any kind: the layer types and the layer table read these.
constexpr int layer_phase_count(LayerKind kind, int stride) noexcept {
  return kind == LayerKind::conv1d ? 1 : stride;
}
constexpr int layer_in_step(LayerKind kind, int stride) noexcept { return kind == LayerKind::conv1d ? stride : 1; }
constexpr int layer_out_step(LayerKind kind, int stride) noexcept { return kind == LayerKind::conv1d ? 1 : stride; }
constexpr Phase layer_phase(LayerKind kind, int p, int kernel, int stride, int padding, int length_out) noexcept {
  return kind == LayerKind::conv1d ? conv1d_phase(kernel, padding, length_out)
                                   : conv_transpose1d_phase(p, kernel, stride, padding, length_out);
}
constexpr Margins layer_margins(LayerKind kind, int kernel, int stride, int padding, int length_in,
                                int length_out) noexcept {
  return kind == LayerKind::conv1d ? conv1d_margins(kernel, stride, padding, length_in, length_out)
                                   : conv_transpose1d_margins(kernel, stride, padding, length_in, length_out);
}

}  // namespace hallucinate

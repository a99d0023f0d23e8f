// The network's shape as a type: every size is a compile-time constant, checked here.
#pragma once

#include <array>
#include <cstddef>
#include <ratio>
#include <type_traits>
#include <utility>

#include "head.hpp"
#include "layers/geometry.hpp"
#include "layers/weight_storage.hpp"

namespace hallucinate {

enum class Skip { none, add };  // "add": encoder outputs are added to the mirrored decoder outputs

// A spec's per-layer lists. Each list names what it holds, so the three padding lists cannot be
// swapped: Spec<N, Channels<...>, EncoderPaddings<...>, DecoderPaddings<...>, OutputPaddings<...>, ...>.
namespace list_kind {
struct channels {};
struct encoder_paddings {};
struct decoder_paddings {};
struct output_paddings {};
}  // namespace list_kind
template <class Kind, int... V>
struct LayerList {
  using kind = Kind;
  static constexpr int size = static_cast<int>(sizeof...(V));
  static constexpr std::array<int, sizeof...(V)> values{{V...}};
};
template <int... C>
using Channels = LayerList<list_kind::channels, C...>;         // encoder output channels per layer
template <int... P>
using EncoderPaddings = LayerList<list_kind::encoder_paddings, P...>;  // Conv1d padding
template <int... P>
using DecoderPaddings = LayerList<list_kind::decoder_paddings, P...>;  // ConvTranspose1d padding
template <int... P>
using OutputPaddings = LayerList<list_kind::output_paddings, P...>;    // ConvTranspose1d output_padding

// Each check below is a struct whose template arguments carry the numbers, so a failing spec prints
// e.g. "decoder_output_length_must_equal_beams<7, 128, 126>": layer 7 gives 128 beams, 126 expected.
namespace spec_check {
template <int layer, int length_in, int padding, int kernel>
struct conv_input_too_short_for_kernel {
  static_assert(length_in + 2 * padding >= kernel,
                "hallucinate spec: an encoder layer's padded input is shorter than the kernel; "
                "template arguments are <layer, length_in, padding, kernel>");
  static constexpr bool ok = true;
};
template <int layer, int length_out>
struct layer_output_length_must_be_positive {
  static_assert(length_out > 0,
                "hallucinate spec: a layer's output length is not positive; template arguments are "
                "<layer, length_out>");
  static constexpr bool ok = true;
};
template <int layer, int length_out, int beams>
struct decoder_output_length_must_equal_beams {
  static_assert(length_out == beams,
                "hallucinate spec: the lengths do not close, the last decoder layer does not give back "
                "N beams; template arguments are <layer, decoder_output_length, N>");
  static constexpr bool ok = true;
};
template <int decoder_layer, int decoder_length, int decoder_channels, int encoder_layer,
          int encoder_length, int encoder_channels>
struct skip_shapes_must_match {
  static_assert(decoder_length == encoder_length && decoder_channels == encoder_channels,
                "hallucinate spec: a skip connection adds tensors of different shapes; template "
                "arguments are <decoder_layer, length, channels, encoder_layer, length, channels>");
  static constexpr bool ok = true;
};
template <int layer, int output_padding, int stride>
struct output_padding_must_be_below_stride {
  static_assert(output_padding >= 0 && output_padding < stride,
                "hallucinate spec: PyTorch requires 0 <= output_padding < stride; template arguments "
                "are <layer, output_padding, stride>");
  static constexpr bool ok = true;
};
template <int layer, int padding>
struct padding_must_not_be_negative {
  static_assert(padding >= 0, "hallucinate spec: negative padding; template arguments are <layer, padding>");
  static constexpr bool ok = true;
};
template <int layer, int channels>
struct channels_must_be_positive {
  static_assert(channels > 0, "hallucinate spec: a channel count is not positive; <layer, channels>");
  static constexpr bool ok = true;
};
}  // namespace spec_check

// The authors' PyTorch module names: layer l's convolution is convs.<l>, its BatchNorm bns.<l>.
inline constexpr const char* torch_conv_name = "convs";
inline constexpr const char* torch_batchnorm_name = "bns";

// One row of a spec's layer table: everything about layer l that the network, the split planner,
// the loader and the trainer need, derived once from the spec's lists (Spec::layer(l)).
struct LayerDescription {
  int index = 0;
  LayerKind kind = LayerKind::conv1d;
  int in_channels = 0, out_channels = 0, kernel = 0, stride = 0, padding = 0, output_padding = 0;
  int length_in = 0, length_out = 0;
  Margins margins;       // input rows read outside [0, length_in)
  int skip_source = -1;  // the encoder layer whose output is added to this layer's output, or -1
  bool last = false;     // the output layer: the head's channels, no ReLU, then the head

  constexpr bool transposed() const noexcept { return kind == LayerKind::conv_transpose1d; }
  constexpr long long weights() const noexcept { return static_cast<long long>(in_channels) * out_channels * kernel; }
  // Multiply-adds of one pass (a ConvTranspose1d counted per input position and tap).
  constexpr long long multiply_adds() const noexcept {
    return static_cast<long long>(transposed() ? length_in : length_out) * weights();
  }
  // PyTorch's tensors: <torch_conv_name>.<index>.{weight,bias} and <torch_batchnorm_name>.<index>.
  // {weight,bias,running_mean,running_var}. The weight's shape: Conv1d [out, in, k], ConvTranspose1d [in, out, k]; every other tensor is [out].
  constexpr int torch_weight_shape(int d) const noexcept {
    return d == 2 ? kernel : ((d == 0) == transposed() ? in_channels : out_channels);
  }
  // Where PyTorch's weight element (o, i, k) is in its tensor.
  constexpr std::size_t torch_index(int o, int i, int k) const noexcept {
    using z = std::size_t;
    return transposed() ? (z(i) * z(out_channels) + z(o)) * z(kernel) + z(k)
                        : (z(o) * z(in_channels) + z(i)) * z(kernel) + z(k);
  }
};

// Spec: the whole network shape.
//   Beams     N, the input and output length (126 in the authors' code, 128 in the paper's text)
//   Ch        encoder output channels, layer by layer (the decoder mirrors them back to 1)
//   EncPad    Conv1d padding per encoder layer
//   DecPad    ConvTranspose1d padding per decoder layer
//   OutPad    ConvTranspose1d output_padding per decoder layer
//   Gamma     the head (head.hpp): a std::ratio gamma for the paper's point head y' = clamp(v, 0, 1)^gamma,
//             or LaplaceHead<gamma> / LaplaceMixtureHead<K, gamma> for a per-beam belief
//   Boundary_ zero padding (a window), or circular (a ring of Beams beams, ring.hpp)
//   TrainedBeams  the N a weights file's metadata must state: the window N a ring's weights come from
//   WeightStorage_  how the folded weights are kept (layers/weight_storage.hpp): Scalar (the default),
//             Fp16 or Int8 (per output channel); S::with_weight_storage<Int8> is S with int8 weights
template <int Beams, class Ch, class EncPad, class DecPad, class OutPad, int Kernel, int Stride,
          Skip SkipMode, class Gamma, class Scalar_, Boundary Boundary_ = Boundary::zero_padding,
          int TrainedBeams = Beams, class WeightStorage_ = Scalar_>
struct Spec {
  using scalar = Scalar_;
  using weight_storage = WeightStorage_;
  using head = head_of_t<Gamma>;
  using gamma = typename head::gamma;
  static constexpr int head_channels = head::channels;
  static constexpr int beams = Beams;
  static constexpr int trained_beams = TrainedBeams;
  static constexpr Boundary boundary = Boundary_;
  static constexpr bool ring = Boundary_ == Boundary::circular;
  static constexpr int kernel = Kernel;
  static constexpr int stride = Stride;
  static constexpr Skip skip = SkipMode;
  static constexpr int depth = Ch::size;    // encoder layers (= decoder layers)
  static constexpr int layers = 2 * depth;  // layer l < depth: Conv1d, else ConvTranspose1d

  // The same layers and weights over another beam count and boundary (ring.hpp).
  template <int OtherBeams, Boundary OtherBoundary>
  using with_boundary = Spec<OtherBeams, Ch, EncPad, DecPad, OutPad, Kernel, Stride, SkipMode, Gamma, Scalar_,
                             OtherBoundary, TrainedBeams, WeightStorage_>;
  // Layer l's weight storage: Int8 keeps the first and last layers in the scalar (weight_storage.hpp).
  template <int l>
  using layer_weight_storage =
      std::conditional_t<keeps_scalar_weights<WeightStorage_>(l, 2 * Ch::size), Scalar_, WeightStorage_>;
  // The same network with its weights kept otherwise (Fp16, Int8, or back to Scalar).
  template <class OtherStorage>
  using with_weight_storage = Spec<Beams, Ch, EncPad, DecPad, OutPad, Kernel, Stride, SkipMode, Gamma, Scalar_,
                                   Boundary_, TrainedBeams, OtherStorage>;

  static_assert(std::is_same<typename Ch::kind, list_kind::channels>::value,
                "hallucinate spec: the second argument must be Channels<...>");
  static_assert(std::is_same<typename EncPad::kind, list_kind::encoder_paddings>::value &&
                    std::is_same<typename DecPad::kind, list_kind::decoder_paddings>::value &&
                    std::is_same<typename OutPad::kind, list_kind::output_paddings>::value,
                "hallucinate spec: the padding lists must be EncoderPaddings<...>, DecoderPaddings<...>, "
                "OutputPaddings<...>, in that order");
  static_assert(std::is_floating_point<Scalar_>::value, "hallucinate spec: Scalar must be float or double");
  static_assert(is_weight_storage<WeightStorage_, Scalar_>,
                "hallucinate spec: WeightStorage must be the Scalar, hallucinate::Fp16 or hallucinate::Int8");
  static_assert(depth >= 1, "hallucinate spec: the channel list is empty");
  static_assert(EncPad::size == depth, "hallucinate spec: EncPad needs one padding per encoder layer");
  static_assert(DecPad::size == depth, "hallucinate spec: DecPad needs one padding per decoder layer");
  static_assert(OutPad::size == depth, "hallucinate spec: OutPad needs one output_padding per decoder layer");
  static_assert(Kernel >= 1 && Stride >= 1, "hallucinate spec: kernel and stride must be positive");
  static_assert(gamma::num > 0, "hallucinate spec: gamma must be positive");
  static_assert(Beams >= 1, "hallucinate spec: N must be positive");

  // The spec's lists, layer by layer.
  static constexpr int in_channels(int l) {
    return l == 0 ? 1 : (l <= depth ? Ch::values[static_cast<std::size_t>(l - 1)]
                                    : Ch::values[static_cast<std::size_t>(layers - l - 1)]);
  }
  static constexpr int out_channels(int l) {
    return l < depth ? Ch::values[static_cast<std::size_t>(l)]
                     : (l == layers - 1 ? head::channels : Ch::values[static_cast<std::size_t>(layers - l - 2)]);
  }
  static constexpr int padding(int l) {
    return l < depth ? EncPad::values[static_cast<std::size_t>(l)]
                     : DecPad::values[static_cast<std::size_t>(l - depth)];
  }
  static constexpr int output_padding(int l) {
    return l < depth ? 0 : OutPad::values[static_cast<std::size_t>(l - depth)];
  }
  // The encoder layer whose output a decoder layer's output is added to, or -1.
  static constexpr int skip_source(int l) {
    return (SkipMode == Skip::add && l >= depth && l < layers - 1) ? layers - 2 - l : -1;
  }

  // The layer table: every layer's description, lengths chained from N.
  static constexpr std::array<LayerDescription, static_cast<std::size_t>(layers)> layer_table() {
    std::array<LayerDescription, static_cast<std::size_t>(layers)> table{};
    int length = Beams;
    for (int l = 0; l < layers; ++l) {
      LayerDescription d;
      d.index = l;
      d.kind = l < depth ? LayerKind::conv1d : LayerKind::conv_transpose1d;
      d.in_channels = in_channels(l);
      d.out_channels = out_channels(l);
      d.kernel = Kernel;
      d.stride = Stride;
      d.padding = padding(l);
      d.output_padding = output_padding(l);
      d.length_in = length;
      d.length_out = layer_length_out(d.kind, Boundary_, length, Kernel, Stride, d.padding, d.output_padding);
      d.margins = layer_margins(d.kind, Kernel, Stride, d.padding, d.length_in, d.length_out);
      d.skip_source = skip_source(l);
      d.last = l == layers - 1;
      table[static_cast<std::size_t>(l)] = d;
      length = d.length_out;
    }
    return table;
  }
  static constexpr LayerDescription layer(int l) { return layer_table()[static_cast<std::size_t>(l)]; }
  static constexpr int length_in(int l) { return layer(l).length_in; }
  static constexpr int length_out(int l) { return layer(l).length_out; }

  // The product of the encoder strides: the lattice a window's start or a ring's beam count keeps to.
  static constexpr int total_stride() {
    int s = 1;
    for (int l = 0; l < depth; ++l) s *= Stride;
    return s;
  }
  // Multiply-adds of one forward pass.
  static constexpr long long multiply_adds() {
    long long total = 0;
    for (const LayerDescription& d : layer_table()) total += d.multiply_adds();
    return total;
  }
  static constexpr long long parameters() {
    long long total = 0;
    for (const LayerDescription& d : layer_table()) total += d.weights() + d.out_channels;
    return total;
  }
};

// Calls f(std::integral_constant<int, l>{}) for every layer l = 0 .. S::layers - 1, in order.
template <class S, class F, int... l>
constexpr void for_each_layer(F&& f, std::integer_sequence<int, l...>) {
  (f(std::integral_constant<int, l>{}), ...);
}
template <class S, class F>
constexpr void for_each_layer(F&& f) {
  for_each_layer<S>(f, std::make_integer_sequence<int, S::layers>{});
}

namespace detail {
template <class S, int l>
constexpr bool check_layer() {
  static_assert(spec_check::channels_must_be_positive<l, S::out_channels(l)>::ok, "");
  static_assert(spec_check::padding_must_not_be_negative<l, S::padding(l)>::ok, "");
  if constexpr (l < S::depth) {
    static_assert(spec_check::conv_input_too_short_for_kernel<l, S::length_in(l), S::padding(l),
                                                              S::kernel>::ok, "");
  } else {
    static_assert(spec_check::output_padding_must_be_below_stride<l, S::output_padding(l), S::stride>::ok, "");
  }
  static_assert(spec_check::layer_output_length_must_be_positive<l, S::length_out(l)>::ok, "");
  if constexpr (S::skip_source(l) >= 0) {
    constexpr int e = S::skip_source(l);
    static_assert(spec_check::skip_shapes_must_match<l, S::length_out(l), S::out_channels(l), e,
                                                     S::length_out(e), S::out_channels(e)>::ok, "");
  }
  return true;
}
template <class S, int... l>
constexpr bool check_layers(std::integer_sequence<int, l...>) {
  return (check_layer<S, l>() && ...);
}
}  // namespace detail

// True for a spec whose every layer fits; otherwise compilation stops at the first failing check.
template <class S>
constexpr bool spec_is_valid() {
  static_assert(detail::check_layers<S>(std::make_integer_sequence<int, S::layers>{}), "");
  static_assert(spec_check::decoder_output_length_must_equal_beams<S::layers - 1,
                S::length_out(S::layers - 1), S::beams>::ok, "");
  return true;
}

using DefaultChannels = Channels<16, 32, 64, 128>;

// The authors' published code: N = 126, first and last padding 3, the others 2.
template <Skip SkipMode = Skip::add, class Gamma = std::ratio<2>, class Scalar = float>
using AuthorsSpec = Spec<126, DefaultChannels, EncoderPaddings<3, 2, 2, 2>, DecoderPaddings<2, 2, 2, 3>,
                         OutputPaddings<1, 1, 1, 1>, 5, 2, SkipMode, Gamma, Scalar>;
// The paper's text: N = 128, padding 2 everywhere.
template <Skip SkipMode = Skip::add, class Gamma = std::ratio<2>, class Scalar = float>
using PaperSpec = Spec<128, DefaultChannels, EncoderPaddings<2, 2, 2, 2>, DecoderPaddings<2, 2, 2, 2>,
                       OutputPaddings<1, 1, 1, 1>, 5, 2, SkipMode, Gamma, Scalar>;
// Table I, configuration 0 (skip connections, gamma 2): the paper's shape and head.
using DefaultSpec = AuthorsSpec<>;
// The same encoder and decoder with a per-beam belief (head.hpp).
using LaplaceSpec = AuthorsSpec<Skip::add, LaplaceHead<std::ratio<2>>>;
using MixtureSpec = AuthorsSpec<Skip::add, LaplaceMixtureHead<2, std::ratio<2>>>;
// One level deeper (a fifth encoder level of 256 channels: twice the receptive field, beams 126 -> 4 at
// the bottleneck) with the mixture head: more context and capacity for a few times the multiply-adds.
using DeepMixtureSpec = Spec<126, Channels<16, 32, 64, 128, 256>, EncoderPaddings<3, 2, 2, 2, 2>,
                             DecoderPaddings<2, 2, 2, 2, 3>, OutputPaddings<1, 1, 1, 1, 1>, 5, 2, Skip::add,
                             LaplaceMixtureHead<2, std::ratio<2>>, float>;
// DeepMixtureSpec at twice the channels of every layer (32-64-128-256-512, about four times the
// multiply-adds): the capacity step of the uncertainty work (docs/uncertainty.md).
using WideMixtureSpec = Spec<126, Channels<32, 64, 128, 256, 512>, EncoderPaddings<3, 2, 2, 2, 2>,
                             DecoderPaddings<2, 2, 2, 2, 3>, OutputPaddings<1, 1, 1, 1, 1>, 5, 2, Skip::add,
                             LaplaceMixtureHead<2, std::ratio<2>>, float>;

}  // namespace hallucinate

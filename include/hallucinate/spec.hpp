// The network's shape as a type: every size is a compile-time constant, checked here.
#pragma once

#include <array>
#include <cstddef>
#include <ratio>
#include <type_traits>

namespace hallucinate {

enum class Skip { none, add };  // "add": encoder outputs are added to the mirrored decoder outputs

template <int... C>
struct Channels {
  static constexpr int size = static_cast<int>(sizeof...(C));
  static constexpr std::array<int, sizeof...(C)> values{{C...}};
};
template <int... P>
struct Paddings {
  static constexpr int size = static_cast<int>(sizeof...(P));
  static constexpr std::array<int, sizeof...(P)> values{{P...}};
};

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

// Spec: the whole network shape.
//   Beams     N, the input and output length (126 in the authors' code, 128 in the paper's text)
//   Ch        encoder output channels, layer by layer (the decoder mirrors them back to 1)
//   EncPad    Conv1d padding per encoder layer
//   DecPad    ConvTranspose1d padding per decoder layer
//   OutPad    ConvTranspose1d output_padding per decoder layer
//   Gamma     std::ratio exponent of the head, y' = clamp(v, 0, 1)^gamma
template <int Beams, class Ch, class EncPad, class DecPad, class OutPad, int Kernel, int Stride,
          Skip SkipMode, class Gamma, class Scalar_>
struct Spec {
  using scalar = Scalar_;
  using gamma = std::ratio<Gamma::num, Gamma::den>;
  static constexpr int beams = Beams;
  static constexpr int trained_beams = Beams;  // the N a weights file's metadata must state
  static constexpr bool ring = false;          // ring.hpp: circular convolutions round a 360 degree scan
  static constexpr int kernel = Kernel;
  static constexpr int stride = Stride;
  static constexpr Skip skip = SkipMode;
  static constexpr int depth = Ch::size;    // encoder layers (= decoder layers)
  static constexpr int layers = 2 * depth;  // layer l < depth: Conv1d, else ConvTranspose1d

  static_assert(std::is_floating_point<Scalar_>::value, "hallucinate spec: Scalar must be float or double");
  static_assert(depth >= 1, "hallucinate spec: the channel list is empty");
  static_assert(EncPad::size == depth, "hallucinate spec: EncPad needs one padding per encoder layer");
  static_assert(DecPad::size == depth, "hallucinate spec: DecPad needs one padding per decoder layer");
  static_assert(OutPad::size == depth, "hallucinate spec: OutPad needs one output_padding per decoder layer");
  static_assert(Kernel >= 1 && Stride >= 1, "hallucinate spec: kernel and stride must be positive");
  static_assert(Gamma::num > 0, "hallucinate spec: gamma must be positive");
  static_assert(Beams >= 1, "hallucinate spec: N must be positive");

  static constexpr int in_channels(int l) {
    return l == 0 ? 1 : (l <= depth ? Ch::values[static_cast<std::size_t>(l - 1)]
                                    : Ch::values[static_cast<std::size_t>(layers - l - 1)]);
  }
  static constexpr int out_channels(int l) {
    return l < depth ? Ch::values[static_cast<std::size_t>(l)]
                     : (l == layers - 1 ? 1 : Ch::values[static_cast<std::size_t>(layers - l - 2)]);
  }
  static constexpr int padding(int l) {
    return l < depth ? EncPad::values[static_cast<std::size_t>(l)]
                     : DecPad::values[static_cast<std::size_t>(l - depth)];
  }
  static constexpr int output_padding(int l) {
    return l < depth ? 0 : OutPad::values[static_cast<std::size_t>(l - depth)];
  }
  // PyTorch's length formulas for Conv1d and ConvTranspose1d.
  static constexpr int length_in(int l) { return l == 0 ? Beams : length_out(l - 1); }
  static constexpr int length_out(int l) {
    return l < depth
               ? floor_div(length_in(l) + 2 * padding(l) - Kernel, Stride) + 1
               : (length_in(l) - 1) * Stride - 2 * padding(l) + (Kernel - 1) + output_padding(l) + 1;
  }
  // The encoder layer whose output a decoder layer's output is added to, or -1.
  static constexpr int skip_source(int l) {
    return (SkipMode == Skip::add && l >= depth && l < layers - 1) ? layers - 2 - l : -1;
  }

  static constexpr int floor_div(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

  // Multiply-adds of one forward pass (ConvTranspose counted per input position and tap).
  static constexpr long long multiply_adds() {
    long long total = 0;
    for (int l = 0; l < layers; ++l) {
      const long long positions = l < depth ? length_out(l) : length_in(l);
      total += positions * in_channels(l) * out_channels(l) * Kernel;
    }
    return total;
  }
  static constexpr long long parameters() {
    long long total = 0;
    for (int l = 0; l < layers; ++l) {
      total += static_cast<long long>(in_channels(l)) * out_channels(l) * Kernel + out_channels(l);
    }
    return total;
  }
};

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
using AuthorsSpec = Spec<126, DefaultChannels, Paddings<3, 2, 2, 2>, Paddings<2, 2, 2, 3>,
                         Paddings<1, 1, 1, 1>, 5, 2, SkipMode, Gamma, Scalar>;
// The paper's text: N = 128, padding 2 everywhere.
template <Skip SkipMode = Skip::add, class Gamma = std::ratio<2>, class Scalar = float>
using PaperSpec = Spec<128, DefaultChannels, Paddings<2, 2, 2, 2>, Paddings<2, 2, 2, 2>,
                       Paddings<1, 1, 1, 1>, 5, 2, SkipMode, Gamma, Scalar>;
// Table I, configuration 0 (skip connections, gamma 2): the shipped model's shape.
using DefaultSpec = AuthorsSpec<>;

}  // namespace hallucinate

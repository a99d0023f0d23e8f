// One inference shared by Parts threads that never wait for each other: part p computes the output
// beams [p * n / Parts, (p + 1) * n / Parts) in its own workspace, and at every layer also the halo
// rows its later layers read (in a ring, round the seam), instead of fetching them from another core.
// Each part is the same network in its own frame of rows: the layers are convolutions over just the
// rows it needs, with the padding shifted to where its rows begin, so every output beam is computed
// by the same arithmetic as in Network::infer and the bits are the same. The halo rows are extra work,
// but less than a core-to-core handover between layers costs (measured in bench/README.md).
#pragma once

#include <array>
#include <climits>
#include <tuple>
#include <utility>

#include "network.hpp"

namespace hallucinate {

namespace detail {

struct RowRange {
  int lo = 0, hi = -1;  // [lo, hi]; a ring's rows may run past either end and wrap round
};

// The input rows a layer (in the whole network's frame) reads to compute output rows `out`.
template <class L>
constexpr RowRange rows_read(RowRange out) {
  RowRange in{INT_MAX, INT_MIN};
  for (int p = 0; p < L::phase_count; ++p) {
    const Phase ph = L::phase(p);
    const int u0 = -floor_div(-(out.lo - ph.first), L::out_step), u1 = floor_div(out.hi - ph.first, L::out_step);
    for (int q = 0; q < ph.taps && u0 <= u1; ++q) {
      const int a = u0 * L::in_step + ph.offset[q], b = u1 * L::in_step + ph.offset[q];
      in.lo = a < in.lo ? a : in.lo;
      in.hi = b > in.hi ? b : in.hi;
    }
  }
  return in;
}

constexpr RowRange clip(RowRange r, int length) { return {r.lo < 0 ? 0 : r.lo, r.hi > length - 1 ? length - 1 : r.hi}; }
constexpr RowRange join(RowRange a, RowRange b) { return {a.lo < b.lo ? a.lo : b.lo, a.hi > b.hi ? a.hi : b.hi}; }

// RowRange of layer l's output: all that layer l + 1 or a skip connection reads, from the rows already
// planned for the layers after it. A window network clips them to its length (beyond it is zero
// padding); a ring keeps them (beyond its ends is the other side of the seam).
template <class S, int l>
constexpr void plan_backwards(std::array<RowRange, S::layers>& r) {
  if constexpr (l >= 0) {
    RowRange need = rows_read<typename layer_of<S, l + 1>::type>(r[std::size_t(l + 1)]);
    for (const LayerDescription& d : S::layer_table())
      if (d.skip_source == l) need = join(need, r[std::size_t(d.index)]);
    r[std::size_t(l)] = S::ring ? need : clip(need, S::length_out(l));
    plan_backwards<S, l - 1>(r);
  }
}

// Which rows of every layer part Part computes, from its share of the last layer's output.
template <class S, int Part, int Parts>
constexpr std::array<RowRange, S::layers> plan_part() {
  std::array<RowRange, S::layers> r{};
  r[std::size_t(S::layers - 1)] = {Part * S::beams / Parts, (Part + 1) * S::beams / Parts - 1};
  plan_backwards<S, S::layers - 2>(r);
  return r;
}

template <class S, int Part, int Parts>
struct part_plan {
  static constexpr int last = S::layers - 1;
  static constexpr std::array<RowRange, S::layers> output = plan_part<S, Part, Parts>();
  static constexpr RowRange input = S::ring ? rows_read<typename layer_of<S, 0>::type>(output[0])
                                        : clip(rows_read<typename layer_of<S, 0>::type>(output[0]), S::beams);
};

// Layer l of part Part: the weights of the whole network's layer, the shape of the part's frame.
template <class S, int Part, int Parts, int l>
struct part_layer {
  using whole = typename layer_of<S, l>::type;
  using plan = part_plan<S, Part, Parts>;
  using T = typename S::scalar;
  static constexpr RowRange out = plan::output[std::size_t(l)];
  static constexpr RowRange in = l == 0 ? plan::input : plan::output[std::size_t(l == 0 ? 0 : l - 1)];
  static_assert(in.lo <= in.hi && out.lo <= out.hi, "hallucinate: a part has no rows (more parts than beams?)");
  static constexpr int rows_in = in.hi - in.lo + 1, rows_out = out.hi - out.lo + 1;
  static constexpr int padding = layer_frame_padding(whole::kind, whole::padding, whole::stride, in.lo, out.lo);
  static_assert(padding >= 0, "hallucinate: a part's frame needs a negative padding");
  using frame = ConvLayer<whole::kind, T, whole::in_channels, whole::out_channels, whole::kernel, whole::stride,
                          padding, rows_in, rows_out>;

  // What the kernels read: the frame's shape, the whole layer's weights.
  static constexpr int in_channels = frame::in_channels, out_channels = frame::out_channels;
  static constexpr int length_in = frame::length_in, length_out = frame::length_out;
  static constexpr int phase_count = frame::phase_count, in_step = frame::in_step, out_step = frame::out_step;
  static constexpr int margin_left = frame::margin_left, margin_right = frame::margin_right;
  static constexpr Phase phase(int p) { return frame::phase(p); }
  using storage = typename whole::storage;
  const decltype(whole::weight)& weight;
  const decltype(whole::bias)& bias;
};

template <class S, int Part, int Parts, class Seq>
struct part_activations;
template <class S, int Part, int Parts, int... l>
struct part_activations<S, Part, Parts, std::integer_sequence<int, l...>> {
  using type = std::tuple<Activation<typename S::scalar, part_layer<S, Part, Parts, l>::rows_in,
                                     part_layer<S, Part, Parts, l>::in_channels,
                                     part_layer<S, Part, Parts, l>::margin_left,
                                     part_layer<S, Part, Parts, l>::margin_right>...>;
};

// One part's activations (its frame's rows of every layer input) and its share of the raw output.
template <class S, int Part, int Parts>
struct PartWorkspace {
  using plan = part_plan<S, Part, Parts>;
  static constexpr RowRange share = plan::output[std::size_t(plan::last)];
  static constexpr int first = share.lo, count = share.hi - share.lo + 1;
  typename part_activations<S, Part, Parts, std::make_integer_sequence<int, S::layers>>::type activations{};
  alignas(64) std::array<typename S::scalar, static_cast<std::size_t>(count) * S::head_channels> raw_output{};
  struct NoBelief {};
  std::conditional_t<is_distribution_head<typename S::head>, Belief<typename S::scalar, S::head::components, count>,
                     NoBelief>
      belief{};  // a distributional head's median, this part's beams
};

template <class S, int Parts, class Seq>
struct split_tuple;
template <class S, int Parts, int... p>
struct split_tuple<S, Parts, std::integer_sequence<int, p...>> {
  using type = std::tuple<PartWorkspace<S, p, Parts>...>;
};

}  // namespace detail

// Every part's workspace for one inference split over Parts threads (each thread touches only its own).
template <class S, int Parts>
struct SplitWorkspace {
  static_assert(Parts >= 1 && Parts <= S::beams, "hallucinate: 1 to beams parts");
  typename detail::split_tuple<S, Parts, std::make_integer_sequence<int, Parts>>::type parts{};
};

namespace detail {

// Not declared inline without the dispatch: the keyword moved GCC's inlining and with it where it
// contracts multiply-adds, and a half then differed from infer by an ulp (-march=native, aarch64).
template <class S, int Part, int Parts, int l, class Wd>
#if HALLUCINATE_DISPATCH
HALLUCINATE_DISPATCH_INLINE
#endif
void run_part_layer(const Network<S>& net, PartWorkspace<S, Part, Parts>& ws) noexcept {
  using PL = part_layer<S, Part, Parts, l>;
  const auto& whole = net.template layer<l>();
  const PL layer{whole.weight, whole.bias};
  const auto* x = std::get<l>(ws.activations).row(0);
  constexpr LayerDescription d = S::layer(l);
  if constexpr (d.last) {
    static_assert(PL::out_channels == S::head_channels, "hallucinate: the last layer gives the head's channels");
    convolve<false, false, Wd>(layer, x, ws.raw_output.data(), static_cast<decltype(x)>(nullptr));
  } else {
    auto* y = std::get<l + 1>(ws.activations).row(0);
    if constexpr (d.skip_source >= 0) {
      constexpr int e = d.skip_source;
      // The skip adds the encoder's output row for row; the encoder's rows begin elsewhere in its frame.
      constexpr int shift = PL::out.lo - part_plan<S, Part, Parts>::output[std::size_t(e)].lo;
      const auto* add = std::get<e + 1>(ws.activations).row(shift);
      convolve<true, true, Wd>(layer, x, y, add);
    } else {
      convolve<true, false, Wd>(layer, x, y, static_cast<decltype(x)>(nullptr));
    }
    run_part_layer<S, Part, Parts, l + 1, Wd>(net, ws);
  }
}

}  // namespace detail

// Part Part of Parts of Network::infer (scaled in, scaled out; in_scale and out_scale 1) or of
// Network::hallucinate (in_scale 1 / max_range, out_scale max_range): reads all of `in`, writes
// out[p * n / Parts, (p + 1) * n / Parts). Parts threads that each call it with their own Part and the
// same arguments together write infer's output, bit for bit, without waiting for one another.
template <int Part, int Parts, class S>
void infer_part(const Network<S>& net, const typename S::scalar* in, typename S::scalar in_scale,
                typename S::scalar* out, typename S::scalar out_scale, SplitWorkspace<S, Parts>& split) noexcept {
  static_assert(Part >= 0 && Part < Parts, "hallucinate: Part must be in [0, Parts)");
  using T = typename S::scalar;
  using plan = detail::part_plan<S, Part, Parts>;
  auto& ws = std::get<Part>(split.parts);
  T* x = std::get<0>(ws.activations).row(0);
  constexpr int n = S::beams, lo = plan::input.lo, hi = plan::input.hi;
  if constexpr (S::ring) {  // rows before 0 and from n on are the other side of the seam (at most one turn)
    static_assert(lo > -n && hi < 2 * n, "hallucinate: a part's halo is longer than the ring");
    constexpr int before = lo < 0 ? -lo : 0, after = hi >= n ? hi - n + 1 : 0;
    constexpr int middle_lo = lo < 0 ? 0 : lo, middle_hi = hi >= n ? n - 1 : hi;
    if constexpr (before > 0) guard_input<T, before>(in + n - before, in_scale, x);
    guard_input<T, middle_hi - middle_lo + 1>(in + middle_lo, in_scale, x + before);
    if constexpr (after > 0) guard_input<T, after>(in, in_scale, x + before + (middle_hi - middle_lo + 1));
  } else {
    guard_input<T, hi - lo + 1>(in + lo, in_scale, x);
  }
  simd::run_with(net.isa(), [&](auto width) { detail::run_part_layer<S, Part, Parts, 0, decltype(width)>(net, ws); });
  using W = detail::PartWorkspace<S, Part, Parts>;
  if constexpr (is_distribution_head<typename S::head>) {
    decode_belief<typename S::head, T, W::count>(ws.raw_output.data(), out_scale, ws.belief);
    quantile(ws.belief, T(0.5), out + W::first);
  } else {
    apply_head<typename S::gamma, T, W::count>(ws.raw_output.data(), out_scale, out + W::first);
  }
}

}  // namespace hallucinate

// The register-blocked kernel shared by Conv1d and ConvTranspose1d. Both are written as "phases":
// outputs t = first + out_step * u (u < count) each summing taps q over input rows u * in_step +
// offset[q]. A Conv1d is one phase (in_step = stride); a stride-s ConvTranspose1d is s phases of a
// stride-1 convolution (polyphase), so no zero-stuffing and no im2col buffer. The output channels are
// the vector dimension; a block of TB positions x OB vectors stays in registers across all inputs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>

#include "geometry.hpp"
#include "simd.hpp"
#include "weight_storage.hpp"

namespace hallucinate {

namespace kernel {

#ifndef HALLUCINATE_REUSE_MAX_VECTORS
#define HALLUCINATE_REUSE_MAX_VECTORS 1
#endif

struct Blocking {
  int positions = 1, vectors = 1;  // TB, OB
};

// Picks TB x OB for one phase by a model of one input row's cost in a block, in half cycles (two
// FMAs and two loads a cycle): its TB x OB FMAs or its loads (OB weight vectors, TB broadcasts),
// whichever is more, and at least 12 for the FMA latency (each accumulator waits for its previous
// FMA: blocks of fewer than 12 accumulators leave the FMA units idle). Ties go to the lower cost
// without that floor. Accumulators, weights and a broadcast must fit the registers, but for one
// register more when OB > TB: the compiler then reads one weight vector from memory at each of its
// TB uses (with TB >= OB it would spill an accumulator). Evaluated at compile time.
constexpr Blocking choose_blocking(int count, int out_vectors, int registers) {
  constexpr long latency_floor = 12;
  Blocking best;
  if (count < 1) return best;
  long best_cost = -1, best_unfloored = -1;
  for (int ob = 1; ob <= 8 && ob <= out_vectors; ob *= 2) {
    if (out_vectors % ob != 0) continue;
    int tb_max = 1;
    while (tb_max < 14 && tb_max < count &&
           ((tb_max + 1) * ob + ob + 1 <= registers || ((tb_max + 1) * ob + ob <= registers && tb_max + 1 < ob)))
      ++tb_max;
    auto block_cost = [&](int positions, long floor) {
      const long fma = static_cast<long>(positions) * ob;
      const long loads = positions + ob + (fma + ob + 1 > registers ? positions : 0);
      const long c = fma > loads ? fma : loads;
      return c > floor ? c : floor;
    };
    auto phase_cost = [&](int tb, long floor) {
      return (out_vectors / ob) *
             ((count / tb) * block_cost(tb, floor) + (count % tb ? block_cost(count % tb, floor) : 0));
    };
    for (int tb = tb_max; tb >= 1; --tb) {
      const long cost = phase_cost(tb, latency_floor), unfloored = phase_cost(tb, 0);
      if (best_cost < 0 || cost < best_cost || (cost == best_cost && unfloored < best_unfloored)) {
        best_cost = cost;
        best_unfloored = unfloored;
        best = Blocking{tb, ob};
      }
    }
  }
  return best;
}

#if HALLUCINATE_SIMD
// W lanes of packed weights from element `at` on, as the scalar (weight_storage.hpp): the scalar's own
// array is loaded as it is; half and int8 are widened on the way into registers, so they stay small
// in memory. An int8 layer's channel scale is applied once per output, in the block's epilogue.
template <class Wd, class T, std::size_t N>
HALLUCINATE_INLINE simd::vec<T, Wd> load_weights(const std::array<T, N>& w, long at) noexcept {
  return simd::load<Wd>(w.data() + at);
}
template <class Wd, class T, std::size_t N>
HALLUCINATE_INLINE simd::vec<T, Wd> load_weights(const Fp16Weights<T, N>& w, long at) noexcept {
  static_assert(sizeof(T) == 4, "hallucinate: fp16 weights need a float scalar");
  using U = typename simd::vector_of<std::uint32_t, Wd::bytes>::type;
  using H = typename simd::vector_of<std::uint16_t, Wd::bytes / 2>::type;
  H h;
  std::memcpy(&h, w.bits.data() + at, sizeof h);
  return half_bits_to_float<U, simd::vec<T, Wd>>(__builtin_convertvector(h, U),
                                             [](const U& m) { return __builtin_convertvector(m, simd::vec<T, Wd>); });
}
template <class Wd, class T, std::size_t N, int Out>
HALLUCINATE_INLINE simd::vec<T, Wd> load_weights(const Int8Weights<T, N, Out>& w, long at) noexcept {
  static_assert(sizeof(T) == 4, "hallucinate: int8 weights need a float scalar");
  using I32 = typename simd::vector_of<std::int32_t, Wd::bytes>::type;
  using I16 = typename simd::vector_of<std::int16_t, Wd::bytes / 2>::type;
  using I8 = typename simd::vector_of<std::int8_t, Wd::bytes / 4>::type;
  I8 q;
  std::memcpy(&q, w.values.data() + at, sizeof q);
  // Through int16: the compilers widen each step in a few vector instructions, a direct int8 -> int32 lane by lane.
  return __builtin_convertvector(__builtin_convertvector(__builtin_convertvector(q, I16), I32), simd::vec<T, Wd>);
}

// Both block kernels' prologue: every accumulator of output vector v starts at its bias (int8: at 0,
// the bias comes after the scale).
template <class Wd, int TB, int OB, class T, class L>
HALLUCINATE_INLINE void start_with_bias(const L& layer, int v0, simd::vec<T, Wd> (&acc)[TB][OB]) noexcept {
  constexpr int W = simd::lanes<T, Wd>;
  for (int v = 0; v < OB; ++v) {
    const simd::vec<T, Wd> b = has_channel_scale<std::decay_t<decltype(layer.weight)>> ? simd::vec<T, Wd>{}
                                                                      : simd::load<Wd>(layer.bias.data() + (v0 + v) * W);
    for (int j = 0; j < TB; ++j) acc[j][v] = b;
  }
}

// And their epilogue: [int8: * scale + bias], [relu], [+ the skip input], store at the phase's output rows.
template <class Wd, class L, int P, int TB, int OB, bool Relu, bool Skip, class T>
HALLUCINATE_INLINE void finish_block(const L& layer, simd::vec<T, Wd> (&acc)[TB][OB], int u0, int v0, T* y,
                                     const T* add) noexcept {
  constexpr int W = simd::lanes<T, Wd>, Out = L::out_channels;
  constexpr Phase ph = L::phase(P);
  for (int j = 0; j < TB; ++j) {
    const int t = ph.first + L::out_step * (u0 + j);
    for (int v = 0; v < OB; ++v) {
      simd::vec<T, Wd> r = acc[j][v];
      if constexpr (has_channel_scale<std::decay_t<decltype(layer.weight)>>)
        r = r * simd::load<Wd>(layer.weight.scale.data() + (v0 + v) * W) + simd::load<Wd>(layer.bias.data() + (v0 + v) * W);
      if constexpr (Relu) r = simd::relu<T>(r);
      if constexpr (Skip) r += simd::load<Wd>(add + t * Out + (v0 + v) * W);
      simd::store(y + t * Out + (v0 + v) * W, r);
    }
  }
}

// y (row stride Out) = [relu](bias + sum_taps x * w) [+ add], for positions u0 .. u0 + TB - 1 of phase P.
template <class Wd, class L, int P, int TB, int OB, bool Relu, bool Skip, class T>
HALLUCINATE_INLINE void block(const L& layer, int u0, int v0, const T* x, T* y, const T* add) noexcept {
  using V = simd::vec<T, Wd>;
  constexpr int W = simd::lanes<T, Wd>, In = L::in_channels, Out = L::out_channels;
  constexpr Phase ph = L::phase(P);
  V acc[TB][OB];
  start_with_bias<Wd, TB, OB, T>(layer, v0, acc);
  for (int q = 0; q < ph.taps; ++q) {
    const T* xr = x + (u0 * L::in_step + ph.offset[q]) * In;
    const long w = static_cast<long>(ph.tap[q]) * In * Out + v0 * W;
    for (int i = 0; i < In; ++i) {
      V wv[OB];
#pragma GCC unroll 8
      for (int v = 0; v < OB; ++v) wv[v] = load_weights<Wd>(layer.weight, w + i * Out + v * W);
#pragma GCC unroll 16
      for (int j = 0; j < TB; ++j) {
        const T xb = xr[j * L::in_step * In + i];  // a scalar, so the broadcast is a load (no add of 0)
#pragma GCC unroll 8
        for (int v = 0; v < OB; ++v) acc[j][v] += xb * wv[v];
      }
    }
  }
  finish_block<Wd, L, P, TB, OB, Relu, Skip>(layer, acc, u0, v0, y, add);
}

// Few output vectors (OB = 1 or 2, e.g. 16 or 32 channels in AVX-512): the block kernel would
// broadcast each input once per tap and so be load-bound. Here every input row of the block is
// broadcast once and feeds all the (position, tap) pairs that read it; the taps' weights stay in
// registers.
template <class Wd, class L, int P, int TB, int OB, bool Relu, bool Skip, class T>
HALLUCINATE_INLINE void block_reuse(const L& layer, int u0, int v0, const T* x, T* y, const T* add) noexcept {
  using V = simd::vec<T, Wd>;
  constexpr int W = simd::lanes<T, Wd>, In = L::in_channels, Out = L::out_channels, S = L::in_step;
  constexpr Phase ph = L::phase(P);
  constexpr int low = ph.offset[0] < ph.offset[ph.taps - 1] ? ph.offset[0] : ph.offset[ph.taps - 1];
  constexpr int high = ph.offset[0] > ph.offset[ph.taps - 1] ? ph.offset[0] : ph.offset[ph.taps - 1];
  V acc[TB][OB];
  start_with_bias<Wd, TB, OB, T>(layer, v0, acc);
  const T* xr = x + u0 * S * In;
  for (int i = 0; i < In; ++i) {
    V w[Phase::max_taps][OB];
#pragma GCC unroll 32
    for (int q = 0; q < ph.taps; ++q)
#pragma GCC unroll 8
      for (int v = 0; v < OB; ++v) w[q][v] = load_weights<Wd>(layer.weight, (ph.tap[q] * In + i) * Out + (v0 + v) * W);
#pragma GCC unroll 64
    for (int r = low; r <= (TB - 1) * S + high; ++r) {
      const T xb = xr[r * In + i];
#pragma GCC unroll 32
      for (int q = 0; q < ph.taps; ++q) {
        const int d = r - ph.offset[q];  // a constant once unrolled: no branch survives
        if (d >= 0 && d % S == 0 && d / S < TB)
#pragma GCC unroll 8
          for (int v = 0; v < OB; ++v) acc[d / S][v] += xb * w[q][v];
      }
    }
  }
  finish_block<Wd, L, P, TB, OB, Relu, Skip>(layer, acc, u0, v0, y, add);
}

// Positions [U0, U1) of phase P.
template <class Wd, class L, int P, int U0, int U1, bool Relu, bool Skip, class T>
HALLUCINATE_INLINE void run_phase(const L& layer, const T* x, T* y, const T* add) noexcept {
  constexpr Phase ph = L::phase(P);
  constexpr int count = U1 - U0;
  constexpr int out_vectors = L::out_channels / simd::lanes<T, Wd>;
  constexpr Blocking b = choose_blocking(count, out_vectors, Wd::registers);
  constexpr int full = count > 0 ? count / b.positions : 0, tail = count > 0 ? count % b.positions : 0;
  constexpr int ob = out_vectors % 2 == 0 ? 2 : 1;  // reuse kernel: taps x OB weights live in registers
  constexpr int reuse_tb_max = (Wd::registers - 2 - ph.taps * ob) / ob;
  constexpr int reuse_tb = reuse_tb_max < 16 ? reuse_tb_max : 16;
  if constexpr (count <= 0) {
    return;
  } else if constexpr (out_vectors <= HALLUCINATE_REUSE_MAX_VECTORS && ph.taps > 1 && reuse_tb >= 4) {
    constexpr int n = count / reuse_tb, rest = count % reuse_tb;
    for (int v0 = 0; v0 < out_vectors; v0 += ob) {
      for (int k = 0; k < n; ++k) block_reuse<Wd, L, P, reuse_tb, ob, Relu, Skip>(layer, U0 + k * reuse_tb, v0, x, y, add);
      if constexpr (rest > 0) block_reuse<Wd, L, P, rest, ob, Relu, Skip>(layer, U0 + n * reuse_tb, v0, x, y, add);
    }
  } else {
    for (int v0 = 0; v0 < out_vectors; v0 += b.vectors) {
      for (int n = 0; n < full; ++n)
        block<Wd, L, P, b.positions, b.vectors, Relu, Skip>(layer, U0 + n * b.positions, v0, x, y, add);
      if constexpr (tail > 0) block<Wd, L, P, tail, b.vectors, Relu, Skip>(layer, U0 + full * b.positions, v0, x, y, add);
    }
  }
}

// One output channel (the decoder's last layer): the input channels are the vector dimension.
template <class Wd, class L, int P, int U0, int U1, class T>
HALLUCINATE_INLINE void run_phase_single_output(const L& layer, const T* x, T* y) noexcept {
  using V = simd::vec<T, Wd>;
  constexpr int W = simd::lanes<T, Wd>, In = L::in_channels;
  constexpr Phase ph = L::phase(P);
  for (int u = U0; u < U1; ++u) {
    V acc = V{};
    for (int q = 0; q < ph.taps; ++q) {
      const T* xr = x + (u * L::in_step + ph.offset[q]) * In;
      const long w = ph.tap[q] * In;
      for (int i = 0; i < In; i += W) acc += simd::load<Wd>(xr + i) * load_weights<Wd>(layer.weight, w + i);
    }
    if constexpr (has_channel_scale<std::decay_t<decltype(layer.weight)>>)
      y[ph.first + L::out_step * u] = layer.bias[0] + layer.weight.scale[0] * simd::sum<T>(acc);
    else
      y[ph.first + L::out_step * u] = layer.bias[0] + simd::sum<T>(acc);
  }
}
#endif

// The portable fallback, and the path for channel counts that are not a multiple of the vector width.
// It is also the reference the vector kernels are held to, for every weight storage.
template <class L, int P, int U0, int U1, bool Relu, bool Skip, class T>
inline void run_phase_plain(const L& layer, const T* x, T* y, const T* add) noexcept {
  constexpr int In = L::in_channels, Out = L::out_channels;
  constexpr bool scaled = has_channel_scale<std::decay_t<decltype(layer.weight)>>;
  constexpr Phase ph = L::phase(P);
  for (int u = U0; u < U1; ++u) {
    T acc[Out];
    for (int o = 0; o < Out; ++o) acc[o] = scaled ? T(0) : layer.bias[static_cast<std::size_t>(o)];
    for (int q = 0; q < ph.taps; ++q) {
      const T* xr = x + (u * L::in_step + ph.offset[q]) * In;
      const std::size_t w = static_cast<std::size_t>(ph.tap[q]) * In * Out;
      for (int i = 0; i < In; ++i)
        for (int o = 0; o < Out; ++o)
          acc[o] += xr[i] * stored_weight(layer.weight, w + static_cast<std::size_t>(i * Out + o));
    }
    const int t = ph.first + L::out_step * u;
    for (int o = 0; o < Out; ++o) {
      T r = acc[o];
      if constexpr (scaled) r = r * layer.weight.scale[static_cast<std::size_t>(o)] + layer.bias[static_cast<std::size_t>(o)];
      if constexpr (Relu) r = r > T(0) ? r : T(0);
      if constexpr (Skip) r += add[t * Out + o];
      y[t * Out + o] = r;
    }
  }
}

template <class Wd, class L, bool Relu, bool Skip, class T, int... P>
HALLUCINATE_DISPATCH_INLINE void run_phases(const L& layer, const T* x, T* y, const T* add,
                                            std::integer_sequence<int, P...>) noexcept {
#if HALLUCINATE_SIMD
  constexpr int W = simd::lanes<T, Wd>;
  if constexpr (L::out_channels % W == 0) {
    (run_phase<Wd, L, P, 0, L::phase(P).count, Relu, Skip>(layer, x, y, add), ...);
    return;
  } else if constexpr (L::out_channels == 1 && L::in_channels % W == 0 && !Relu && !Skip) {
    (run_phase_single_output<Wd, L, P, 0, L::phase(P).count>(layer, x, y), ...);
    return;
  }
#endif
  (run_phase_plain<L, P, 0, L::phase(P).count, Relu, Skip>(layer, x, y, add), ...);
}

}  // namespace kernel

// y = [relu](layer(x)) [+ add]; x, y, add point at row 0 of position-major buffers.
template <bool Relu, bool Skip, class Wd = simd::native_width, class L, class T>
HALLUCINATE_DISPATCH_INLINE void convolve(const L& layer, const T* x, T* y, const T* add) noexcept {
  kernel::run_phases<Wd, L, Relu, Skip>(layer, x, y, add, std::make_integer_sequence<int, L::phase_count>{});
}

}  // namespace hallucinate

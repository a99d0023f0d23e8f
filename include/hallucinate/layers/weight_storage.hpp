// How a layer keeps its folded weights (the spec's WeightStorage): as the scalar itself (the default),
// as IEEE binary16 (Fp16: half the bytes), or as int8 with one scalar scale per output channel (Int8:
// a quarter). The BatchNorm folded into a layer scales each output channel by its own factor, so one
// scale per output channel loses little where one per layer would lose the small channels. Biases,
// activations and the arithmetic stay in the scalar: the kernel converts weights as it loads them, so
// the weights stay small in memory (a microcontroller's flash) and no activation is quantised.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#if defined(__GNUC__) || defined(__clang__)
#define HALLUCINATE_WEIGHT_INLINE inline __attribute__((always_inline))
#else
#define HALLUCINATE_WEIGHT_INLINE inline
#endif

namespace hallucinate {

struct Fp16 {};  // weights stored as IEEE half, converted to the scalar in the kernel
struct Int8 {};  // weights stored as int8 q; the weight is q * scale[output channel]

template <class Storage, class Scalar>
inline constexpr bool is_weight_storage =
    std::is_same<Storage, Scalar>::value || std::is_same<Storage, Fp16>::value || std::is_same<Storage, Int8>::value;

// Int8 keeps the network's first and last layers (the scan's one input channel, the head's few
// output channels; a fraction of a percent of the weights) in the scalar: rounding them to int8 moved
// the navigation benchmark's collisions, rounding the others did not (docs/smaller_weights.md).
template <class Storage>
constexpr bool keeps_scalar_weights(int layer, int layers) noexcept {
  return std::is_same<Storage, Int8>::value && (layer == 0 || layer == layers - 1);
}

// The name a weights file's metadata gives the storage ("weight_storage", io/metadata.hpp).
template <class Storage>
constexpr const char* weight_storage_name() noexcept {
  if constexpr (std::is_same<Storage, Fp16>::value) return "fp16";
  else if constexpr (std::is_same<Storage, Int8>::value) return "int8";
  else return "float";
}

// A layer's packed weights [kernel][in][out] in half bits.
template <class T, std::size_t N>
struct Fp16Weights {
  alignas(64) std::array<std::uint16_t, N> bits{};
  static constexpr std::size_t size() noexcept { return N; }
};
// ... or in int8, with the scale of each output channel.
template <class T, std::size_t N, int Out>
struct Int8Weights {
  alignas(64) std::array<std::int8_t, N> values{};
  alignas(64) std::array<T, static_cast<std::size_t>(Out)> scale{};
  static constexpr std::size_t size() noexcept { return N; }
};

namespace detail {
template <class Storage, class T, std::size_t N, int Out>
struct stored_weights {
  using type = std::array<T, N>;
};
template <class T, std::size_t N, int Out>
struct stored_weights<Fp16, T, N, Out> {
  using type = Fp16Weights<T, N>;
};
template <class T, std::size_t N, int Out>
struct stored_weights<Int8, T, N, Out> {
  using type = Int8Weights<T, N, Out>;
};
}  // namespace detail
template <class Storage, class T, std::size_t N, int Out>
using stored_weights_t = typename detail::stored_weights<Storage, T, N, Out>::type;

template <class W>
inline constexpr bool has_channel_scale = false;
template <class T, std::size_t N, int Out>
inline constexpr bool has_channel_scale<Int8Weights<T, N, Out>> = true;

// Half bits -> float, exact for every finite half, by integer arithmetic (no denormal float is
// formed, so a core that flushes denormals converts the same). U is uint32 or a vector of them, F
// float or a vector of them, to_float converts U's small integers to F: the kernel's vector version
// (conv_kernel.hpp) is this same code.
// (The kernel's vectors are wider than the flags' only inside functions compiled for them, layers/isa.hpp.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
template <class U, class F, class ToFloat>
HALLUCINATE_WEIGHT_INLINE F half_bits_to_float(const U& u, ToFloat to_float) noexcept {
  const U sign = (u & 0x8000u) << 16;
  const U normal = ((u & 0x7fffu) << 13) + (112u << 23);  // exponent rebiased 15 -> 127
  const F tiny = to_float(u & 0x3ffu) * 0x1p-24f;         // a subnormal half: m * 2^-24
  U tiny_bits;
  std::memcpy(&tiny_bits, &tiny, sizeof tiny_bits);
  const U bits = ((u & 0x7c00u) == 0u ? tiny_bits : normal) | sign;
  F f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}
#pragma GCC diagnostic pop
inline float half_to_float(std::uint16_t h) noexcept {
  return half_bits_to_float<std::uint32_t, float>(h, [](std::uint32_t m) { return static_cast<float>(m); });
}

// Element `index` of packed weights as the scalar, without the channel scale (the kernel applies it once per output).
template <class T, std::size_t N>
inline T stored_weight(const std::array<T, N>& w, std::size_t index) noexcept {
  return w[index];
}
template <class T, std::size_t N>
inline T stored_weight(const Fp16Weights<T, N>& w, std::size_t index) noexcept {
  return static_cast<T>(half_to_float(w.bits[index]));
}
template <class T, std::size_t N, int Out>
inline T stored_weight(const Int8Weights<T, N, Out>& w, std::size_t index) noexcept {
  return static_cast<T>(w.values[index]);
}

}  // namespace hallucinate

// Portable SIMD through the compiler's vector extensions (GCC and Clang, any target): the width follows
// the flags the user compiles with (AVX-512, AVX, SSE2, NEON), nothing here forces -march. Chosen over
// Eigen's packets (no fixed-size register blocking API) and xsimd (an extra dependency for three ops).
// Without vector extensions (e.g. MSVC), HALLUCINATE_SIMD is 0 and the layers use plain loops.
#pragma once

#include <cstring>

#if (defined(__GNUC__) || defined(__clang__)) && !defined(HALLUCINATE_NO_SIMD)
#define HALLUCINATE_SIMD 1
#define HALLUCINATE_INLINE inline __attribute__((always_inline))
#else
#define HALLUCINATE_SIMD 0
#define HALLUCINATE_INLINE inline
#endif

// On x86 without AVX2 and FMA in the flags (a distribution's build), the layers are also compiled
// for the wider instruction sets and the widest the CPU has runs (isa.hpp).
#if HALLUCINATE_SIMD && (defined(__x86_64__) || defined(__i386__)) && !(defined(__AVX2__) && defined(__FMA__)) && \
    !defined(HALLUCINATE_NO_DISPATCH)
#define HALLUCINATE_DISPATCH 1
// Those wider vectors pass between always-inlined helpers that the dispatch compiles only inside a
// function for their instruction set, yet GCC warns, at the end of the unit, that their calling
// convention differs without AVX. No such call exists: -Wpsabi is off from here to the unit's end.
#pragma GCC diagnostic ignored "-Wpsabi"
// The calls between a dispatched function and the kernels: always inlined, for Clang, whose
// flatten stops at functions that are merely inline (they would be compiled for the flags' width).
#define HALLUCINATE_DISPATCH_INLINE HALLUCINATE_INLINE
#else
#define HALLUCINATE_DISPATCH 0
#define HALLUCINATE_DISPATCH_INLINE inline
#endif

namespace hallucinate::simd {

// A vector width and its register count, as a kernel's template parameter: the flags' own
// (native_width below), or one of the run-time dispatch's x86 instruction sets (isa.hpp).
template <int Bytes, int Registers>
struct Width {
  static constexpr int bytes = Bytes, registers = Registers;
};

#if HALLUCINATE_SIMD
#if defined(__AVX512F__)
inline constexpr int bytes = 64, registers = 32;
#elif defined(__AVX__)
inline constexpr int bytes = 32, registers = 16;
#elif defined(__aarch64__)
inline constexpr int bytes = 16, registers = 32;
#else
inline constexpr int bytes = 16, registers = 16;
#endif
using native_width = Width<bytes, registers>;

template <class T, int Bytes>
struct vector_of {
  typedef T type __attribute__((vector_size(Bytes)));
};
template <class T, class Wd = native_width>
using vec = typename vector_of<T, Wd::bytes>::type;
template <class T, class Wd = native_width>
inline constexpr int lanes = Wd::bytes / static_cast<int>(sizeof(T));

template <class Wd = native_width, class T>
HALLUCINATE_INLINE vec<T, Wd> load(const T* p) noexcept {
  vec<T, Wd> v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class T, class V>
HALLUCINATE_INLINE void store(T* p, const V& v) noexcept {
  std::memcpy(p, &v, sizeof v);
}
template <class Wd = native_width, class T>
HALLUCINATE_INLINE vec<T, Wd> broadcast(T x) noexcept {
  return vec<T, Wd>{} + x;
}
template <class T, class V>
HALLUCINATE_INLINE V relu(const V& v) noexcept {
  return v > T(0) ? v : T(0);  // a select, no branch; NaN -> 0
}
template <class T, class V>
HALLUCINATE_INLINE T sum(const V& v) noexcept {
  T s = T(0);
  for (int i = 0; i < static_cast<int>(sizeof(V) / sizeof(T)); ++i) s += v[i];
  return s;
}
#else
// One lane: the same calls on plain scalars, for code that is written once for both (train/kernels.hpp).
inline constexpr int bytes = 0, registers = 0;
using native_width = Width<0, 0>;
template <class T, class Wd = native_width>
inline constexpr int lanes = 1;
template <class T, class Wd = native_width>
using vec = T;
template <class T>
HALLUCINATE_INLINE T load(const T* p) noexcept {
  return *p;
}
template <class T>
HALLUCINATE_INLINE void store(T* p, T v) noexcept {
  *p = v;
}
#endif

}  // namespace hallucinate::simd

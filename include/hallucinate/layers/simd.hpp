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

namespace hallucinate::simd {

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

template <class T>
struct vector_of;
template <>
struct vector_of<float> {
  typedef float type __attribute__((vector_size(bytes)));
};
template <>
struct vector_of<double> {
  typedef double type __attribute__((vector_size(bytes)));
};
template <class T>
using vec = typename vector_of<T>::type;
template <class T>
inline constexpr int lanes = bytes / static_cast<int>(sizeof(T));

template <class T>
HALLUCINATE_INLINE vec<T> load(const T* p) noexcept {
  vec<T> v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class T>
HALLUCINATE_INLINE void store(T* p, vec<T> v) noexcept {
  std::memcpy(p, &v, sizeof v);
}
template <class T>
HALLUCINATE_INLINE vec<T> broadcast(T x) noexcept {
  return vec<T>{} + x;
}
template <class T>
HALLUCINATE_INLINE vec<T> relu(vec<T> v) noexcept {
  return v > T(0) ? v : T(0);  // a select, no branch; NaN -> 0
}
template <class T>
HALLUCINATE_INLINE T sum(vec<T> v) noexcept {
  T s = T(0);
  for (int i = 0; i < lanes<T>; ++i) s += v[i];
  return s;
}
#else
// One lane: the same calls on plain scalars, for code that is written once for both (train/kernels.hpp).
inline constexpr int bytes = 0, registers = 0;
template <class T>
inline constexpr int lanes = 1;
template <class T>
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

// Small dense products over activations laid out position-major, one sample after another.
// A convolution is a matrix product whose "rows" are windows of consecutive positions: with the
// layout [sample][position][channel], the K taps of a window are K*C consecutive numbers, so no
// im2col copy is needed; a row map says where row r starts. All sizes the compiler needs are
// template arguments, so each layer gets its own fully unrolled register tiles.
#pragma once

#include <cstddef>

#include "../layers/simd.hpp"

namespace hallucinate::train {

// Row r of a matrix that spans a batch: sample r / per_sample, local row r % per_sample.
template <class T>
struct RowMap {
  T* base = nullptr;
  int per_sample = 1;
  std::ptrdiff_t sample_stride = 0;  // elements between two samples' first rows
  std::ptrdiff_t row_stride = 0;     // elements between consecutive rows of one sample
  T* at(int r) const noexcept {
    return base + (r / per_sample) * sample_stride + (r % per_sample) * row_stride;
  }
};

namespace kernel_detail {

// Vectors of the width the compiler was told it may use (layers/simd.hpp, one lane without vector
// extensions). Register tile: 6 rows x 4 vectors = 24 accumulators where there are 32 vector
// registers (AVX-512, NEON), 6 x 2 = 12 with 16 (AVX, SSE); measured faster per training step.
template <class T>
using vec = simd::vec<T>;
template <class T>
inline constexpr int width = simd::lanes<T>;
constexpr int tile_rows = 6, tile_vectors = simd::registers >= 32 ? 4 : 2;

// A register tile of MR x NV accumulator vectors, and its one step: acc[m][..] += a(m) * b[..], a row
// of NV vectors of B against MR scalars. Both products below are loops of this step.
template <class T, int MR, int NV>
HALLUCINATE_INLINE void clear_tile(vec<T> (&acc)[MR][NV]) noexcept {
#pragma GCC unroll 16
  for (int m = 0; m < MR; ++m)
#pragma GCC unroll 16
    for (int v = 0; v < NV; ++v) acc[m][v] = vec<T>{};
}
template <class T, int MR, int NV, class A>
HALLUCINATE_INLINE void tile_step(vec<T> (&acc)[MR][NV], const T* b, A&& a) noexcept {
  vec<T> bv[NV];
#pragma GCC unroll 16
  for (int v = 0; v < NV; ++v) bv[v] = simd::load(b + v * width<T>);
#pragma GCC unroll 16
  for (int m = 0; m < MR; ++m) {
    const T av = a(m);
#pragma GCC unroll 16
    for (int v = 0; v < NV; ++v) acc[m][v] += av * bv[v];
  }
}

// c[m][n0 ..) (=|+=) sum_p a[m][p] * B[p][n0 ..) for NV vectors of columns. Rows of C may overlap
// in memory: each row is added in turn, after the previous row's store, so overlapping windows sum.
template <class T, int P, int N, int MR, int NV, bool Add>
inline void product_tile(const T* const* a, T* const* c, const T* b, const T* bias) noexcept {
  using v_t = vec<T>;
  constexpr int W = width<T>;
  v_t acc[MR][NV];
  clear_tile<T>(acc);
  for (int p = 0; p < P; ++p)
    tile_step<T>(acc, b + static_cast<std::ptrdiff_t>(p) * N, [&](int m) { return a[m][p]; });
#pragma GCC unroll 16
  for (int m = 0; m < MR; ++m) {
#pragma GCC unroll 16
    for (int v = 0; v < NV; ++v) {
      T* cm = c[m] + v * W;
      if constexpr (Add) {
        simd::store(cm, simd::load(cm) + acc[m][v]);
      } else if (bias != nullptr) {
        simd::store(cm, acc[m][v] + simd::load(bias + v * W));
      } else {
        simd::store(cm, acc[m][v]);
      }
    }
  }
}

// The same for the last N % width columns, in plain scalar code (only the 1-channel layers).
template <class T, int P, int N, int MR, int NR, bool Add>
inline void product_tail(const T* const* a, T* const* c, const T* b, const T* bias) noexcept {
  T acc[MR][NR] = {};
  for (int p = 0; p < P; ++p)
    for (int m = 0; m < MR; ++m)
      for (int n = 0; n < NR; ++n) acc[m][n] += a[m][p] * b[static_cast<std::ptrdiff_t>(p) * N + n];
  for (int m = 0; m < MR; ++m)
    for (int n = 0; n < NR; ++n) {
      if constexpr (Add) c[m][n] += acc[m][n];
      else c[m][n] = acc[m][n] + (bias ? bias[n] : T(0));
    }
}

template <class T, int P, int N, int NV, int NR, bool Add>
inline void product_columns(const RowMap<const T>& a, const RowMap<T>& c, int rows, const T* b, int n0,
                            const T* bias) noexcept {
  const T* an[tile_rows];
  T* cn[tile_rows];
  const T* bn = b + n0;
  const T* biasn = bias ? bias + n0 : nullptr;
  int r = 0;
  for (; r + tile_rows <= rows; r += tile_rows) {
    for (int m = 0; m < tile_rows; ++m) {
      an[m] = a.at(r + m);
      cn[m] = c.at(r + m) + n0;
    }
    if constexpr (NV > 0) product_tile<T, P, N, tile_rows, NV, Add>(an, cn, bn, biasn);
    else product_tail<T, P, N, tile_rows, NR, Add>(an, cn, bn, biasn);
  }
  for (; r < rows; ++r) {
    an[0] = a.at(r);
    cn[0] = c.at(r) + n0;
    if constexpr (NV > 0) product_tile<T, P, N, 1, NV, Add>(an, cn, bn, biasn);
    else product_tail<T, P, N, 1, NR, Add>(an, cn, bn, biasn);
  }
}

}  // namespace kernel_detail

// C[r][n] = bias[n] + sum_p A[r][p] * B[p][n]   (Add = false; bias may be null)
// C[r][n] += sum_p A[r][p] * B[p][n]            (Add = true; C rows may overlap)
// for r < rows; A rows hold P values, B is P x N dense, C rows N values.
template <class T, int P, int N, bool Add>
inline void product(const RowMap<const T>& a, const RowMap<T>& c, int rows, const T* b,
                    const T* bias = nullptr) noexcept {
  using namespace kernel_detail;
  constexpr int W = width<T>;
  constexpr int vectors = N / W;
  constexpr int pairs = vectors / tile_vectors;
  for (int j = 0; j < pairs; ++j) product_columns<T, P, N, tile_vectors, 0, Add>(a, c, rows, b, j * tile_vectors * W, bias);
  if constexpr (vectors % tile_vectors != 0)
    product_columns<T, P, N, vectors % tile_vectors, 0, Add>(a, c, rows, b, pairs * tile_vectors * W, bias);
  if constexpr (N % W != 0) product_columns<T, P, N, 0, N % W, Add>(a, c, rows, b, vectors * W, bias);
}

namespace kernel_detail {
// G[m0 + m][n0 ..) += sum over rows r of A[r][m0 + m] * B[r][n0 ..): a register tile of a weight
// gradient, summed over every window of every sample before it touches memory.
template <class T, int M, int N, int MR, int NV, int NR>
inline void outer_tile(const RowMap<const T>& a, const RowMap<const T>& b, int samples, int m0, int n0,
                       T* g) noexcept {
  using v_t = vec<T>;
  constexpr int W = width<T>;
  if constexpr (NV > 0) {
    v_t acc[MR][NV];
    clear_tile<T>(acc);
    for (int s = 0; s < samples; ++s) {
      const T* ar = a.base + s * a.sample_stride + m0;
      const T* br = b.base + s * b.sample_stride + n0;
      for (int t = 0; t < a.per_sample; ++t, ar += a.row_stride, br += b.row_stride)
        tile_step<T>(acc, br, [ar](int m) { return ar[m]; });
    }
#pragma GCC unroll 16
    for (int m = 0; m < MR; ++m)
#pragma GCC unroll 16
      for (int v = 0; v < NV; ++v) {
        T* gp = g + static_cast<std::ptrdiff_t>(m0 + m) * N + n0 + v * W;
        simd::store(gp, simd::load(gp) + acc[m][v]);
      }
  } else {
    T acc[MR][NR] = {};
    for (int s = 0; s < samples; ++s) {
      const T* ar = a.base + s * a.sample_stride + m0;
      const T* br = b.base + s * b.sample_stride + n0;
      for (int t = 0; t < a.per_sample; ++t, ar += a.row_stride, br += b.row_stride)
        for (int m = 0; m < MR; ++m)
          for (int n = 0; n < NR; ++n) acc[m][n] += ar[m] * br[n];
    }
    for (int m = 0; m < MR; ++m)
      for (int n = 0; n < NR; ++n) g[static_cast<std::ptrdiff_t>(m0 + m) * N + n0 + n] += acc[m][n];
  }
}

template <class T, int M, int N, int NV, int NR>
inline void outer_columns(const RowMap<const T>& a, const RowMap<const T>& b, int samples, int n0, T* g) noexcept {
  int m = 0;
  for (; m + tile_rows <= M; m += tile_rows) outer_tile<T, M, N, tile_rows, NV, NR>(a, b, samples, m, n0, g);
  for (; m < M; ++m) outer_tile<T, M, N, 1, NV, NR>(a, b, samples, m, n0, g);
}
}  // namespace kernel_detail

// G (M x N, dense) += sum over samples s and rows t < a.per_sample of A[s][t]^T B[s][t]:
// A rows hold M values, B rows N values (a and b share per_sample).
template <class T, int M, int N>
inline void outer_sum(const RowMap<const T>& a, const RowMap<const T>& b, int samples, T* g) noexcept {
  using namespace kernel_detail;
  constexpr int W = width<T>;
  constexpr int vectors = N / W;
  constexpr int pairs = vectors / tile_vectors;
  for (int j = 0; j < pairs; ++j) outer_columns<T, M, N, tile_vectors, 0>(a, b, samples, j * tile_vectors * W, g);
  if constexpr (vectors % tile_vectors != 0)
    outer_columns<T, M, N, vectors % tile_vectors, 0>(a, b, samples, pairs * tile_vectors * W, g);
  if constexpr (N % W != 0) outer_columns<T, M, N, 0, N % W>(a, b, samples, vectors * W, g);
}

}  // namespace hallucinate::train

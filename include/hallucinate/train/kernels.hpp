// Small dense products over activations laid out position-major, one sample after another.
// A convolution is a matrix product whose "rows" are windows of consecutive positions: with the
// layout [sample][position][channel], the K taps of a window are K*C consecutive numbers, so no
// im2col copy is needed; a row map says where row r starts. All sizes the compiler needs are
// template arguments, so each layer gets its own fully unrolled register tiles.
#pragma once

#include <cstddef>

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

// Columns per register tile: two 64-byte vectors.
template <class T>
constexpr int tile_columns = static_cast<int>(128 / sizeof(T));
constexpr int tile_rows = 6;

// c[m] (=|+=) sum_p a[m][p] * B[p][n0 .. n0 + NR). Rows of C may overlap in memory: each row is
// added in turn, never read before the previous row's store, so overlapping windows sum correctly.
template <class T, int P, int N, int MR, int NR, bool Add>
inline void product_tile(const T* const* a, T* const* c, const T* b, const T* bias) noexcept {
  T acc[MR][NR];
#pragma GCC unroll 64
  for (int m = 0; m < MR; ++m)
#pragma GCC unroll 64
    for (int n = 0; n < NR; ++n) acc[m][n] = T(0);
  for (int p = 0; p < P; ++p) {
    const T* bp = b + static_cast<std::ptrdiff_t>(p) * N;
#pragma GCC unroll 64
    for (int m = 0; m < MR; ++m) {
      const T av = a[m][p];
#pragma GCC unroll 64
      for (int n = 0; n < NR; ++n) acc[m][n] += av * bp[n];
    }
  }
#pragma GCC unroll 64
  for (int m = 0; m < MR; ++m) {
    T* cm = c[m];
    if constexpr (Add) {
#pragma GCC unroll 64
      for (int n = 0; n < NR; ++n) cm[n] += acc[m][n];
    } else if (bias != nullptr) {
#pragma GCC unroll 64
      for (int n = 0; n < NR; ++n) cm[n] = acc[m][n] + bias[n];
    } else {
#pragma GCC unroll 64
      for (int n = 0; n < NR; ++n) cm[n] = acc[m][n];
    }
  }
}

template <class T, int P, int N, int NR, bool Add>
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
    product_tile<T, P, N, tile_rows, NR, Add>(an, cn, bn, biasn);
  }
  for (; r < rows; ++r) {
    an[0] = a.at(r);
    cn[0] = c.at(r) + n0;
    product_tile<T, P, N, 1, NR, Add>(an, cn, bn, biasn);
  }
}

}  // namespace kernel_detail

// C[r][n] = bias[n] + sum_p A[r][p] * B[p][n]   (Add = false; bias may be null)
// C[r][n] += sum_p A[r][p] * B[p][n]            (Add = true; C rows may overlap)
// for r < rows; A rows hold P values, B is P x N dense, C rows N values.
template <class T, int P, int N, bool Add>
inline void product(const RowMap<const T>& a, const RowMap<T>& c, int rows, const T* b,
                    const T* bias = nullptr) noexcept {
  constexpr int NR = kernel_detail::tile_columns<T>;
  constexpr int full = N / NR;
  for (int j = 0; j < full; ++j) kernel_detail::product_columns<T, P, N, NR, Add>(a, c, rows, b, j * NR, bias);
  if constexpr (N % NR != 0)
    kernel_detail::product_columns<T, P, N, N % NR, Add>(a, c, rows, b, full * NR, bias);
}

namespace kernel_detail {
// G[m0 + m][n0 + n] += sum over rows r of A[r][m0 + m] * B[r][n0 + n]: a register tile of a
// weight gradient, summed over every window of every sample before it touches memory.
template <class T, int M, int N, int MR, int NR>
inline void outer_tile(const RowMap<const T>& a, const RowMap<const T>& b, int samples, int m0, int n0,
                       T* g) noexcept {
  T acc[MR][NR];
#pragma GCC unroll 64
  for (int m = 0; m < MR; ++m)
#pragma GCC unroll 64
    for (int n = 0; n < NR; ++n) acc[m][n] = T(0);
  for (int s = 0; s < samples; ++s) {
    const T* ar = a.base + s * a.sample_stride + m0;
    const T* br = b.base + s * b.sample_stride + n0;
    for (int t = 0; t < a.per_sample; ++t, ar += a.row_stride, br += b.row_stride) {
#pragma GCC unroll 64
      for (int m = 0; m < MR; ++m) {
        const T av = ar[m];
#pragma GCC unroll 64
        for (int n = 0; n < NR; ++n) acc[m][n] += av * br[n];
      }
    }
  }
#pragma GCC unroll 64
  for (int m = 0; m < MR; ++m)
#pragma GCC unroll 64
    for (int n = 0; n < NR; ++n) g[static_cast<std::ptrdiff_t>(m0 + m) * N + n0 + n] += acc[m][n];
}

template <class T, int M, int N, int NR>
inline void outer_columns(const RowMap<const T>& a, const RowMap<const T>& b, int samples, int n0, T* g) noexcept {
  int m = 0;
  for (; m + tile_rows <= M; m += tile_rows) outer_tile<T, M, N, tile_rows, NR>(a, b, samples, m, n0, g);
  for (; m < M; ++m) outer_tile<T, M, N, 1, NR>(a, b, samples, m, n0, g);
}
}  // namespace kernel_detail

// G (M x N, dense) += sum over samples s and rows t < a.per_sample of A[s][t]^T B[s][t]:
// A rows hold M values, B rows N values (a and b share per_sample).
template <class T, int M, int N>
inline void outer_sum(const RowMap<const T>& a, const RowMap<const T>& b, int samples, T* g) noexcept {
  constexpr int NR = kernel_detail::tile_columns<T>;
  constexpr int full = N / NR;
  for (int j = 0; j < full; ++j) kernel_detail::outer_columns<T, M, N, NR>(a, b, samples, j * NR, g);
  if constexpr (N % NR != 0) kernel_detail::outer_columns<T, M, N, N % NR>(a, b, samples, full * NR, g);
}

}  // namespace hallucinate::train

// A piecewise polynomial and its derivative at many times in one pass, with the
// arithmetic of scipy.interpolate.PPoly's evaluation (the same bits).
//
// Why by hand: waypoints() builds its spline with SciPy and keeps it as a PPoly;
// SciPy evaluates a PPoly a value at a time through a function call per value
// (230 µs for 10,001 samples of x, y, z), and the derivative in a second pass.
// plan() wants both at every sample: here they share the interval search and the
// powers of s, in a loop over plain arrays (SciPy's coefficients, unchanged).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace taylorik::bindings {

/// The most coefficients a piece may have (degree 15): the powers of s are kept on the stack.
constexpr std::ptrdiff_t kMaxPieceOrder = 16;

// The interval i of the breakpoints x[0..n) (ascending, n ≥ 2) with
// x[i] ≤ v < x[i+1], or n − 2 for v = x[n−1]; −1 for v outside [x[0], x[n−1]]
// or NaN. As scipy's find_interval_ascending without extrapolation, whose answer
// is this unique i (an empty interval [x[i], x[i]] is never one, except the last
// at v = x[n−1], as there). `hint` is the previous answer: times usually ascend.
inline std::ptrdiff_t find_interval(const double* x, std::ptrdiff_t n, double v, std::ptrdiff_t hint) {
  if (!(v >= x[0] && v <= x[n - 1])) return -1;
  if (v == x[n - 1]) return n - 2;
  if (hint >= 0 && x[hint] <= v && v < x[hint + 1]) return hint;
  if (hint >= 0 && hint + 2 < n && x[hint + 1] <= v && v < x[hint + 2]) return hint + 1;
  return std::upper_bound(x, x + n, v) - x - 1;
}

// One row: value and derivative at s = t − x[i] from the interval's coefficients
// `a` (k of the value then k − 1 of the derivative, lowest power first, `cols`
// apart). K and C are k and cols when known at compile time (0: from k, cols).
template <int K, int C>
inline void row_sums(const double* a, std::ptrdiff_t k, std::ptrdiff_t cols, double s, bool outside,
                     double* out, double* dout) {
  if (K) k = K;
  if (C) cols = C;
  double powers[kMaxPieceOrder];
  double z = 1.0;
  for (std::ptrdiff_t j = 0; j < k; ++j) {
    powers[j] = z;
    z *= s;
  }
  const double* da = a + k * cols;
  for (std::ptrdiff_t col = 0; col < cols; ++col) {
    double sum = 0.0, dsum = 0.0;
    for (std::ptrdiff_t j = 0; j < k; ++j) sum = sum + a[j * cols + col] * powers[j];
    for (std::ptrdiff_t j = 0; j < k - 1; ++j) dsum = dsum + da[j * cols + col] * powers[j];
    out[col] = sum;
    dout[col] = outside ? 0.0 : dsum;
  }
}

// Value and derivative of the piecewise polynomial (c, x) at the times t[0..rows),
// each time first clipped to [0, end] (np.clip), the derivative set to 0 where the
// time was outside it (the path holds its ends).
//
// c: k × m × cols (C order) coefficients, highest power first, on intervals
// [x[i], x[i+1]), m = n − 1, 2 ≤ k ≤ kMaxPieceOrder; dc: (k − 1) × m × cols, those of its
// derivative (PPoly.derivative()). value, rate: rows × cols (C order). A row whose
// clipped time is NaN is NaN. Each sum is Σ_j c[k−1−j] s^j in increasing j with s^j
// by repeated products, s = t − x[i]: scipy's evaluate_poly1.
inline void evaluate_piecewise(const double* c, const double* dc, std::ptrdiff_t k, const double* x,
                               std::ptrdiff_t n, std::ptrdiff_t cols, const double* t, std::ptrdiff_t rows,
                               double end, double* value, double* rate) {
  const std::ptrdiff_t m = n - 1, plane = m * cols, width = (2 * k - 1) * cols;
  // Each interval's coefficients side by side, lowest power first, value's then the
  // derivative's: [i][j][col]. In SciPy's layout one row's 2k − 1 coefficients of a
  // column are m·cols doubles apart, a cache line each.
  std::vector<double> local(std::size_t(m * width));
  for (std::ptrdiff_t i = 0; i < m; ++i) {
    double* at = local.data() + i * width;
    for (std::ptrdiff_t j = 0; j < k; ++j)
      for (std::ptrdiff_t col = 0; col < cols; ++col)
        at[j * cols + col] = c[(k - 1 - j) * plane + i * cols + col];
    at += k * cols;
    for (std::ptrdiff_t j = 0; j < k - 1; ++j)
      for (std::ptrdiff_t col = 0; col < cols; ++col)
        at[j * cols + col] = dc[(k - 2 - j) * plane + i * cols + col];
  }
  // waypoints()' quintic in x, y, z, with the sizes fixed: the loops unrolled, 2.4 times
  // as fast
  const bool quintic = k == 6 && cols == 3;
  std::ptrdiff_t hint = -1;
  for (std::ptrdiff_t r = 0; r < rows; ++r) {
    const double held = std::min(std::max(t[r], 0.0), end);
    const bool outside = t[r] < 0.0 || t[r] > end;
    const std::ptrdiff_t i = find_interval(x, n, held, hint);
    double* out = value + r * cols;
    double* dout = rate + r * cols;
    if (i < 0) {
      std::fill(out, out + cols, std::nan(""));
      std::fill(dout, dout + cols, std::nan(""));
      continue;
    }
    hint = i;
    const double* a = local.data() + i * width;
    if (quintic) {
      row_sums<6, 3>(a, k, cols, held - x[i], outside, out, dout);
    } else {
      row_sums<0, 0>(a, k, cols, held - x[i], outside, out, dout);
    }
  }
}

}  // namespace taylorik::bindings

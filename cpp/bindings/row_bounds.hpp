// plan()'s pass over its path samples before the run: the anchoring shift and
// what its checks need (each coordinate's range, the farthest distance), together.
//
// Why in C++: in numpy the shift is three strided passes and the checks five
// reductions more over the (K, 3) samples; plan() runs them on every call.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace taylorik::bindings {

struct RowBounds {
  double lo[3] = {0.0, 0.0, 0.0};  // each column's smallest finite value (0 when it has none)
  double hi[3] = {0.0, 0.0, 0.0};  // and its largest
  double distance = NAN;           // the largest distance from the origin on the chosen columns
                                   // over the rows finite there (NaN when none is)
};

// Moves the rows × 3 array `p` in place so that its row 0 lands on `tip` (3
// values; null: no move, as p + 0.0 would turn −0.0 into 0.0): offset = tip − p[0],
// then p[k][c] + offset[c] (numpy's p[:, c] += offset[c]). Then bounds it: each
// column's finite range, and the largest √Σ p[k][c]² over the columns with use[c]
// among the rows where that sum is finite (as plan()'s numpy check had it).
inline RowBounds shift_and_bound(double* p, std::ptrdiff_t rows, const double* tip, const bool use[3]) {
  RowBounds b;
  if (rows == 0) return b;
  if (tip) {
    const double offset[3] = {tip[0] - p[0], tip[1] - p[1], tip[2] - p[2]};
    for (std::ptrdiff_t k = 0; k < 3 * rows; k += 3) {
      p[k] += offset[0];
      p[k + 1] += offset[1];
      p[k + 2] += offset[2];
    }
  }
  // First as if every value were finite (the usual case), branch-free, in two lanes of
  // rows (each running minimum is a chain of dependent operations: two halve its wait);
  // a non-finite value makes `check` NaN, or a distance overflows, and then the careful
  // pass below decides.
  struct Lane {
    double lo0 = HUGE_VAL, lo1 = HUGE_VAL, lo2 = HUGE_VAL, hi0 = -HUGE_VAL, hi1 = -HUGE_VAL, hi2 = -HUGE_VAL;
    double far = 0.0, check = 0.0;
    void add(const double* row, const bool use[3]) {
      const double x = row[0], y = row[1], z = row[2];
      lo0 = std::min(lo0, x), lo1 = std::min(lo1, y), lo2 = std::min(lo2, z);
      hi0 = std::max(hi0, x), hi1 = std::max(hi1, y), hi2 = std::max(hi2, z);
      check += (x - x) + (y - y) + (z - z);  // 0, or NaN once a value is not finite
      // a column left out adds 0 (not 0 · v², NaN where v² overflows); a sum that
      // overflows leaves `far` infinite, and the careful pass decides
      far = std::max(far, (use[0] ? x * x : 0.0) + (use[1] ? y * y : 0.0) + (use[2] ? z * z : 0.0));
    }
  };
  Lane even, odd;
  std::ptrdiff_t k = 0;
  for (; k + 1 < rows; k += 2) {
    even.add(p + 3 * k, use);
    odd.add(p + 3 * k + 3, use);
  }
  if (k < rows) even.add(p + 3 * k, use);
  if (even.check + odd.check == 0.0 && std::isfinite(std::max(even.far, odd.far))) {
    b.lo[0] = std::min(even.lo0, odd.lo0), b.lo[1] = std::min(even.lo1, odd.lo1);
    b.lo[2] = std::min(even.lo2, odd.lo2), b.hi[0] = std::max(even.hi0, odd.hi0);
    b.hi[1] = std::max(even.hi1, odd.hi1), b.hi[2] = std::max(even.hi2, odd.hi2);
    b.distance = std::sqrt(std::max(even.far, odd.far));
    return b;
  }
  bool seen[3] = {false, false, false};
  double best = -1.0;
  for (std::ptrdiff_t k = 0; k < rows; ++k) {
    const double* row = p + 3 * k;
    double d2 = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double v = row[c];
      if (std::isfinite(v)) {
        if (!seen[c] || v < b.lo[c]) b.lo[c] = v;
        if (!seen[c] || v > b.hi[c]) b.hi[c] = v;
        seen[c] = true;
      }
      if (use[c]) d2 += v * v;
    }
    if (std::isfinite(d2) && d2 > best) best = d2;
  }
  if (best >= 0.0) b.distance = std::sqrt(best);
  return b;
}

}  // namespace taylorik::bindings

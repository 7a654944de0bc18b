// Cholesky factorisation of the small (1×1 to 6×6) matrix J Jᵀ the loop
// solves with at every step.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>

// GCC keeps compute() and solve() out of line inside the large step function,
// where the two calls were a sizeable part of a step (benchmarks/README.md);
// forced inline they fuse with the fixed-size code around them.
#if defined(__GNUC__)
#define TAYLORIK_INLINE inline __attribute__((always_inline))
#else
#define TAYLORIK_INLINE inline
#endif

namespace taylorik {

/// A = L Lᵀ for a symmetric positive definite M×M A, M ≤ 6, fully unrolled.
///
/// Written by hand because Eigen's LLT runs its general unblocked loop out of
/// line even for a fixed 3×3 matrix, a sizeable part of a step (figure:
/// benchmarks/README.md). The arithmetic is the textbook one, in the same order
/// (column by column), so it rounds like Eigen's.
template <int M>
class SmallCholesky {
  static_assert(M >= 1 && M <= 6, "task matrices are 1×1 to 6×6");

 public:
  using Matrix = Eigen::Matrix<double, M, M>;
  using Vector = Eigen::Matrix<double, M, 1>;

  /// Factor A (only its lower triangle is read). ok() is false when a pivot
  /// is not > 0, i.e. A is not numerically positive definite.
  TAYLORIK_INLINE void compute(const Matrix& A) {
    ok_ = true;
    for (int j = 0; j < M; ++j) {
      double d = A(j, j);
      for (int k = 0; k < j; ++k) d -= L_(j, k) * L_(j, k);
      if (!(d > 0.0)) {
        ok_ = false;
        // solve() gives NaN, never garbage (only the lower triangle is ever read or written)
        L_.template triangularView<Eigen::Lower>().setConstant(std::numeric_limits<double>::quiet_NaN());
        return;
      }
      L_(j, j) = std::sqrt(d);
      for (int i = j + 1; i < M; ++i) {
        double a = A(i, j);
        for (int k = 0; k < j; ++k) a -= L_(i, k) * L_(j, k);
        L_(i, j) = a / L_(j, j);
      }
    }
  }

  bool ok() const { return ok_; }

  /// det(A) = Π L_jj² (NaN after a failed factorisation).
  double determinant() const {
    const double r = L_.diagonal().prod();
    return r * r;
  }

  /// L⁻¹ (lower triangular) by forward substitution.
  Matrix inverse_factor() const {
    Matrix X = Matrix::Zero();
    for (int j = 0; j < M; ++j) {
      X(j, j) = 1.0 / L_(j, j);
      for (int i = j + 1; i < M; ++i) {
        double s = 0.0;
        for (int k = j; k < i; ++k) s -= L_(i, k) * X(k, j);
        X(i, j) = s / L_(i, i);
      }
    }
    return X;
  }

  /// x = A⁻¹ b by forward and back substitution.
  TAYLORIK_INLINE Vector solve(const Vector& b) const {
    Vector y;
    for (int i = 0; i < M; ++i) {
      double s = b(i);
      for (int k = 0; k < i; ++k) s -= L_(i, k) * y(k);
      y(i) = s / L_(i, i);
    }
    for (int i = M - 1; i >= 0; --i) {
      double s = y(i);
      for (int k = i + 1; k < M; ++k) s -= L_(k, i) * y(k);
      y(i) = s / L_(i, i);
    }
    return y;
  }

 private:
  Matrix L_ = Matrix::Zero();
  bool ok_ = false;
};

}  // namespace taylorik

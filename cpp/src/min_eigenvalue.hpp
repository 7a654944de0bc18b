// The smallest eigenvalue of the task matrix J Jᵀ, watched at every step.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "small_cholesky.hpp"

namespace taylorik {

/// λ_min of the M×M symmetric A = J Jᵀ (M ≤ 3), built so that the planner
/// pays almost nothing on the steps where λ_min cannot be a new minimum, and
/// little on the others. Accurate to ~100 ε·tr(A) on every route (absolute:
/// forming J Jᵀ in floating point already moves its eigenvalues by ~ε·tr).
///
/// M = 3: with c1 the sum of A's principal 2×2 minors, the characteristic
/// polynomial is p(x) = det − c1 x + tr x² − x³ = (λ1 − x)(λ2 − x)(λ3 − x).
/// On [0, λ1] it is convex (p'' = 2 tr − 6x > 0, as λ1 ≤ tr/3) and decreasing
/// (p' rises to p'(λ1) < 0). So λ1 > x exactly when x ≤ tr/3, p'(x) < 0 and
/// p(x) > 0: rules_out() is that test, a dozen flops and no division.
/// (M = 2: p = det − tr x + x², and λ1 > x exactly when 2x < tr and p(x) > 0.)
///
/// value() gives λ1 itself. M = 3: Newton on p, started from the previous
/// step's λ1 when that step computed it (λ1 moves by O(σ) per step, so two
/// iterations do) and otherwise from det / c1 ≤ λ1 (c1 / det = Σ 1/λ_i), from
/// where the iterates climb to λ1. The root x is then checked to be the
/// smallest: the other two eigenvalues solve t² − (tr − x) t + det/x = 0 and
/// are ≥ x iff 3x ≤ tr and 2x³ − tr x² + det ≥ 0. M = 2: det / λ_max, the
/// form of the smaller root that does not cancel.
///
/// Rounding: det, c1 and so p(x) carry an error of ~ε·tr·c1, which moves a
/// root of p by that over |p'|. Both routes through p are therefore taken
/// only where |p'| ≥ c1/100 at the point tested (for value(), the Newton
/// result), which bounds the absolute error by ~100 ε·tr. (Relative accuracy
/// is not promised for λ_min below ~1e-12·tr: there, deep inside any
/// singularity threshold, a near double root can leave Newton 1% short; the
/// planner's reported minimum is an SVD of J in any case.) For clustered
/// eigenvalues, or an A that is not positive definite, rules_out() declines
/// and value() asks Eigen's iterative solver (~ε·tr always; its closed form
/// computeDirect errs by up to 7e-9·tr there, like any method through p).
template <int M>
class MinEigenvalue {
 public:
  using Matrix = Eigen::Matrix<double, M, M>;

  /// True when λ_min(A) > level is certain. The level is raised by 1e-6 of
  /// itself and by 1e-12·tr, beyond the ~100 ε·tr rounding of the test.
  // Always inlined: it runs every step, and out of line its call cost a tenth of it.
  TAYLORIK_INLINE static bool rules_out(const Matrix& A, const SmallCholesky<M>& chol, double level) {
    if (!chol.ok()) return false;
    const double tr = A.trace(), x = level * (1 + 1e-6) + 1e-12 * tr;
    if constexpr (M == 1) {
      return A(0, 0) > x;
    } else if constexpr (M > 3) {
      // λ_min ≥ 1/tr(A⁻¹) = 1/‖L⁻¹‖_F², within a factor M of λ_min
      const Matrix Linv = chol.inverse_factor();
      return Linv.squaredNorm() * x < 1.0;
    } else if constexpr (M == 2) {
      return tr - 2 * x >= 0.01 * tr && chol.determinant() - x * (tr - x) > 0.0;
    } else {
      const double c1 = minors(A);
      return 3 * x <= tr && c1 - x * (2 * tr - 3 * x) >= 0.01 * c1 &&
             chol.determinant() - x * (c1 - x * (tr - x)) > 0.0;
    }
  }

  /// λ_min(A) at step k (the step lets the next call start from this one).
  double value(const Matrix& A, const SmallCholesky<M>& chol, Eigen::Index k) {
    const double v = compute(A, chol, k == last_step_ + 1 ? last_ : 0.0);
    last_ = v;
    last_step_ = k;
    return v;
  }

 private:
  // c1: the sum of the principal 2×2 minors of a 3×3 A.
  static double minors(const Matrix& A) {
    return A(0, 0) * A(1, 1) - A(0, 1) * A(0, 1) + A(0, 0) * A(2, 2) - A(0, 2) * A(0, 2) + A(1, 1) * A(2, 2) -
           A(1, 2) * A(1, 2);
  }

  static double iterative(const Matrix& A) {
    return Eigen::SelfAdjointEigenSolver<Matrix>(A, Eigen::EigenvaluesOnly).eigenvalues()(0);
  }

  static double compute(const Matrix& A, const SmallCholesky<M>& chol, double warm) {
    if constexpr (M == 1) {
      return A(0, 0);
    } else if constexpr (M > 3) {
      return iterative(A);  // pose tasks: Eigen's solver (the bound above skips most steps)
    } else if constexpr (M == 2) {
      if (!chol.ok()) return iterative(A);
      const double lmax = 0.5 * A.trace() + std::hypot(0.5 * (A(0, 0) - A(1, 1)), A(1, 0));
      return chol.determinant() / lmax;
    } else {
      if (!chol.ok()) return iterative(A);
      const double det = chol.determinant(), tr = A.trace(), c1 = minors(A);
      double x = warm > 0.0 ? warm : det / c1;
      for (int it = 0; it < 8; ++it) {
        const double dp = x * (2 * tr - 3 * x) - c1;
        const double step = (det - x * (c1 - x * (tr - x))) / dp;
        x -= step;
        // Quadratic convergence: a step of 1e-8·x leaves an error of ~1e-16·x.
        if (std::abs(step) <= 1e-8 * x + 1e-16 * tr) {
          const bool smallest = x > 0.0 && 3 * x <= tr && x * x * (2 * x - tr) + det >= 0.0;
          const bool clear = c1 - x * (2 * tr - 3 * x) >= 0.01 * c1;
          if (smallest && clear) return x;
          break;
        }
      }
      return iterative(A);
    }
  }

  double last_ = 0.0;
  Eigen::Index last_step_ = -2;
};

}  // namespace taylorik

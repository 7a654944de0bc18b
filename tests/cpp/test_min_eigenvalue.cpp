// The loop's small linear algebra (cpp/src): the unrolled Cholesky of J Jᵀ and
// the watch on its smallest eigenvalue, against Eigen's general solvers.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <random>

#include "min_eigenvalue.hpp"
#include "small_cholesky.hpp"

using taylorik::MinEigenvalue;
using taylorik::SmallCholesky;

namespace {

// A = U diag(λ) Uᵀ with U a random rotation: eigenvalues known exactly.
template <int M>
Eigen::Matrix<double, M, M> with_eigenvalues(const Eigen::Matrix<double, M, 1>& lambda, std::mt19937& gen) {
  std::normal_distribution<double> n;
  Eigen::Matrix<double, M, M> G;
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < M; ++j) G(i, j) = n(gen);
  const Eigen::Matrix<double, M, M> U = Eigen::HouseholderQR<Eigen::Matrix<double, M, M>>(G).householderQ();
  Eigen::Matrix<double, M, M> A = U * lambda.asDiagonal() * U.transpose();
  return 0.5 * (A + A.transpose());
}

// Spectra that stress each route: well separated, ill-conditioned (σ_min down
// to 1e-5 of σ_max, the loop's range above singular_threshold), clustered
// at the bottom, and all equal.
template <int M>
std::vector<Eigen::Matrix<double, M, 1>> spectra(std::mt19937& gen) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Matrix<double, M, 1>> out;
  for (int i = 0; i < 300; ++i) {
    Eigen::Matrix<double, M, 1> l;
    for (int j = 0; j < M; ++j) l(j) = std::pow(10.0, -10 * u(gen));  // 1e-10 … 1
    out.push_back(l);
    if (M > 1) {
      l(1) = l(0) * (1 + 1e-9 * u(gen));  // a near tie at the bottom
      out.push_back(l);
    }
  }
  out.push_back(Eigen::Matrix<double, M, 1>::Constant(0.3));
  return out;
}

template <int M>
void check_min_eigenvalue() {
  std::mt19937 gen(7);
  for (const auto& lambda : spectra<M>(gen)) {
    const auto A = with_eigenvalues<M>(lambda, gen);
    SmallCholesky<M> chol;
    chol.compute(A);
    ASSERT_TRUE(chol.ok());
    Eigen::Matrix<double, M, 1> sorted = lambda;
    std::sort(sorted.data(), sorted.data() + M);
    const double tr = A.trace(), lmin = sorted(0);
    // Forming A from U rounds each entry by ~ε·tr, which moves its eigenvalues
    // by as much (Weyl); the routes of value() add at most ~100 ε·tr (see
    // min_eigenvalue.hpp): 3e-14·tr covers both.
    const double noise = 3e-14 * tr;
    MinEigenvalue<M> watch;
    EXPECT_NEAR(watch.value(A, chol, 0), lmin, noise) << lambda.transpose();
    // A warm start from a poor guess (the largest eigenvalue, as if the last
    // step's λ_min had crossed over) must still end on the smallest.
    MinEigenvalue<M> warm;
    const auto B = with_eigenvalues<M>(Eigen::Matrix<double, M, 1>::Constant(sorted(M - 1)), gen);
    SmallCholesky<M> cb;
    cb.compute(B);
    warm.value(B, cb, 0);
    EXPECT_NEAR(warm.value(A, chol, 1), lmin, noise) << lambda.transpose();
    // rules_out is certain: never at or above λ_min (minus the noise)...
    EXPECT_FALSE(MinEigenvalue<M>::rules_out(A, chol, lmin - noise)) << lambda.transpose();
    // ...and tight: 1e-4 below λ_min it rules out whenever λ_min stands clear
    // of the others (|p'(λ_min)| ≥ 2% of c1, twice the test's own margin) and
    // 1e-4·λ_min clears the level's 1e-12·tr raise.
    bool clear = true;
    if constexpr (M == 2) clear = sorted(1) - lmin >= 0.02 * tr;
    if constexpr (M == 3) {
      const double c1 = sorted(0) * sorted(1) + sorted(0) * sorted(2) + sorted(1) * sorted(2);
      clear = (sorted(1) - lmin) * (sorted(2) - lmin) >= 0.02 * c1;
    }
    if (clear && lmin > 1e-7 * tr) {
      EXPECT_TRUE(MinEigenvalue<M>::rules_out(A, chol, lmin * (1 - 1e-4))) << lambda.transpose();
    }
  }
}

TEST(MinEigenvalue, AgreesWithKnownSpectra1x1) { check_min_eigenvalue<1>(); }
TEST(MinEigenvalue, AgreesWithKnownSpectra2x2) { check_min_eigenvalue<2>(); }
TEST(MinEigenvalue, AgreesWithKnownSpectra3x3) { check_min_eigenvalue<3>(); }

TEST(MinEigenvalue, WarmStartFollowsADriftingMinimum) {
  // As in the loop: λ_min drifts by ~1e-4 relative per step.
  std::mt19937 gen(3);
  const auto U = with_eigenvalues<3>(Eigen::Vector3d(1, 2, 3), gen);  // any symmetric basis
  const Eigen::Matrix3d V = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(U).eigenvectors();
  MinEigenvalue<3> watch;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d lambda(0.2 * std::exp(-1e-3 * k), 0.5, 1.1);
    const Eigen::Matrix3d A = V * lambda.asDiagonal() * V.transpose();
    SmallCholesky<3> chol;
    chol.compute(A);
    ASSERT_NEAR(watch.value(A, chol, k), lambda(0), 1e-14 * A.trace()) << "step " << k;
  }
}

TEST(MinEigenvalue, NotPositiveDefiniteIsNeverRuledOut) {
  const Eigen::Matrix3d A = Eigen::Vector3d(1.0, 0.5, -1e-3).asDiagonal();
  SmallCholesky<3> chol;
  chol.compute(A);
  EXPECT_FALSE(chol.ok());
  EXPECT_FALSE(MinEigenvalue<3>::rules_out(A, chol, 0.0));
  MinEigenvalue<3> watch;
  EXPECT_NEAR(watch.value(A, chol, 0), -1e-3, 1e-15);
}

TEST(SmallCholesky, SolvesLikeEigen) {
  std::mt19937 gen(11);
  std::normal_distribution<double> n;
  for (int i = 0; i < 200; ++i) {
    Eigen::Matrix<double, 3, 6> J;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 6; ++c) J(r, c) = n(gen);
    const Eigen::Matrix3d A = J * J.transpose();
    const Eigen::Vector3d b(n(gen), n(gen), n(gen));
    SmallCholesky<3> chol;
    chol.compute(A);
    ASSERT_TRUE(chol.ok());
    const Eigen::Vector3d x = chol.solve(b), y = A.llt().solve(b);
    // Both are backward stable: the forward errors are ~κ(A)·ε relative.
    const double kappa = A.norm() * A.inverse().norm();
    EXPECT_LE((x - y).norm(), 10 * kappa * 2.2e-16 * y.norm());
    EXPECT_NEAR(chol.determinant(), A.determinant(), 1e-12 * kappa * std::abs(A.determinant()));
  }
}

TEST(SmallCholesky, FailedFactorisationGivesNaN) {
  SmallCholesky<2> chol;
  chol.compute((Eigen::Matrix2d() << 1, 2, 2, 1).finished());  // eigenvalues 3 and −1
  EXPECT_FALSE(chol.ok());
  EXPECT_TRUE(chol.solve(Eigen::Vector2d(1, 1)).array().isNaN().all());
}

}  // namespace

// The yardstick of the speed benchmarks: Eq. 8 for the PUMA560 position task
// written by hand for that one arm, as a user chasing speed would write it:
// standard DH kinematics fused with the Jacobian, fixed-size Eigen, no checks.
// It keeps the same outputs as taylorik::plan (q and e at every step).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace taylorik::bench {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct HandwrittenResult {
  RowMatrix q, error;
};

// PUMA560 tip position and position Jacobian (3×6), standard DH, d1 = 0.
inline void puma560_kinematics(const Vector6d& q, Eigen::Vector3d& p, Eigen::Matrix<double, 3, 6>& J) {
  static const double a[6] = {0, 0.4318, 0.0203, 0, 0, 0};
  static const double d[6] = {0, 0, 0.15005, 0.4318, 0, 0};
  static const double ca[6] = {0, 1, 0, 0, 0, 1};    // cos α, α = π/2, 0, −π/2, π/2, −π/2, 0
  static const double sa[6] = {1, 0, -1, 1, -1, 0};  // sin α
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d o = Eigen::Vector3d::Zero();
  Eigen::Vector3d z[6], origin[6];
  for (int i = 0; i < 6; ++i) {
    z[i] = R.col(2);
    origin[i] = o;
    const double ct = std::cos(q(i)), st = std::sin(q(i));
    Eigen::Matrix3d A;
    A << ct, -st * ca[i], st * sa[i], st, ct * ca[i], -ct * sa[i], 0, sa[i], ca[i];
    o.noalias() += R * Eigen::Vector3d(a[i] * ct, a[i] * st, d[i]);
    R = R * A;
  }
  p = o;
  for (int i = 0; i < 6; ++i) J.col(i) = z[i].cross(p - origin[i]);
}

// Eqs. 9 and 8 on sampled desired positions P and velocities Pdot ((N+1)×3).
inline void handwritten_puma560_plan(const Eigen::Ref<const RowMatrix>& P,
                                     const Eigen::Ref<const RowMatrix>& Pdot, const Vector6d& q0,
                                     double sigma, double h, HandwrittenResult& out) {
  const Eigen::Index N = P.rows() - 1;
  out.q.resize(N + 1, 6);
  out.error.resize(N + 1, 3);
  out.q.row(0) = q0.transpose();
  Eigen::Vector3d p;
  Eigen::Matrix<double, 3, 6> J;
  Eigen::LDLT<Eigen::Matrix3d> ldlt;
  for (Eigen::Index k = 0;; ++k) {
    const Vector6d qk = out.q.row(k).transpose();
    puma560_kinematics(qk, p, J);
    const Eigen::Vector3d e = p - P.row(k).transpose();
    out.error.row(k) = e.transpose();
    if (k == N) break;
    ldlt.compute(J * J.transpose());
    Vector6d next;
    if (k < 4) {
      next = qk + J.transpose() * ldlt.solve(sigma * Pdot.row(k).transpose() - h * e);
    } else {
      next = 5.0 / 24 * qk + 0.5 * out.q.row(k - 1).transpose() + 0.25 * out.q.row(k - 2).transpose() +
             (1.0 / 6) * out.q.row(k - 3).transpose() - 0.125 * out.q.row(k - 4).transpose() +
             J.transpose() * ldlt.solve(2 * sigma * Pdot.row(k).transpose() - h * e);
    }
    out.q.row(k + 1) = next.transpose();
  }
}

}  // namespace taylorik::bench

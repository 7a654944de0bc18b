// The Jacobian by central differences of Robot::pose, for the kinematics tests.
#pragma once

#include <Eigen/Core>

#include "taylorik/robot.hpp"

namespace taylorik::testing {

/// Central differences of pose(q) with step eps (rad or m): position rows from dp/dq_i,
/// angular rows from the skew matrix dR/dq_i Rᵀ = [ω_i]×. Its error is O(eps²) from the
/// third derivatives plus O(ε/eps) from rounding.
inline Jacobian finite_difference_jacobian(const Robot& r, const Eigen::VectorXd& q, double eps) {
  Jacobian J(6, r.dof());
  const Eigen::Matrix3d R = r.pose(q).topLeftCorner<3, 3>();
  for (int i = 0; i < r.dof(); ++i) {
    Eigen::VectorXd qp = q, qm = q;
    qp(i) += eps;
    qm(i) -= eps;
    const Eigen::Matrix4d Tp = r.pose(qp), Tm = r.pose(qm);
    J.block<3, 1>(0, i) = (Tp.topRightCorner<3, 1>() - Tm.topRightCorner<3, 1>()) / (2 * eps);
    const Eigen::Matrix3d W =
        (Tp.topLeftCorner<3, 3>() - Tm.topLeftCorner<3, 3>()) / (2 * eps) * R.transpose();
    J.block<3, 1>(3, i) << W(2, 1), W(0, 2), W(1, 0);
  }
  return J;
}

}  // namespace taylorik::testing

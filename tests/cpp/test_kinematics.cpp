#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "taylorik/robot.hpp"

using taylorik::Robot;

namespace {

Robot bundled(const std::string& name) {
  return Robot::from_urdf_file(std::string(TAYLORIK_URDF_DIR) + "/" + name + ".urdf", "base_link",
                               "tool0");
}

Eigen::VectorXd random_q(const Robot& r, std::mt19937& gen) {
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  Eigen::VectorXd q(r.dof());
  for (int i = 0; i < r.dof(); ++i) q(i) = u(gen);
  return q;
}

// Central differences of pose(q): position rows from dp/dq_i, angular rows
// from the skew matrix dR/dq_i Rᵀ = [ω_i]×.
taylorik::Jacobian finite_difference_jacobian(const Robot& r, const Eigen::VectorXd& q, double eps) {
  taylorik::Jacobian J(6, r.dof());
  const Eigen::Matrix3d R = r.pose(q).topLeftCorner<3, 3>();
  for (int i = 0; i < r.dof(); ++i) {
    Eigen::VectorXd qp = q, qm = q;
    qp(i) += eps;
    qm(i) -= eps;
    const Eigen::Matrix4d Tp = r.pose(qp), Tm = r.pose(qm);
    J.block<3, 1>(0, i) = (Tp.topRightCorner<3, 1>() - Tm.topRightCorner<3, 1>()) / (2 * eps);
    const Eigen::Matrix3d W = (Tp.topLeftCorner<3, 3>() - Tm.topLeftCorner<3, 3>()) / (2 * eps) * R.transpose();
    J.block<3, 1>(3, i) << W(2, 1), W(0, 2), W(1, 0);
  }
  return J;
}

Eigen::Matrix4d dh(double a, double d, double alpha, double theta) {
  Eigen::Matrix4d T;
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  T << ct, -st * ca, st * sa, a * ct,
       st, ct * ca, -ct * sa, a * st,
       0, sa, ca, d,
       0, 0, 0, 1;
  return T;
}

}  // namespace

class BundledArm : public ::testing::TestWithParam<const char*> {};

TEST_P(BundledArm, JacobianMatchesCentralDifferencesOfPose) {
  const Robot r = bundled(GetParam());
  std::mt19937 gen(7);
  // ε = 1e-6: truncation O(ε²)·|f'''| ≈ 1e-12, rounding ≈ 1e-16·|p|/ε ≤ 1e-9 for
  // reaches of a few metres, so 1e-8 leaves margin and still catches a wrong column.
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_q(r, gen);
    const taylorik::Jacobian J = r.jacobian(q);
    const taylorik::Jacobian Jfd = finite_difference_jacobian(r, q, 1e-6);
    EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-8) << GetParam() << " at q = " << q.transpose();
  }
}

INSTANTIATE_TEST_SUITE_P(All, BundledArm, ::testing::Values("planar5", "puma560", "ur5"));

struct DH {
  const char* arm;
  double a[6], d[6], alpha[6];
};

class StandardDH : public ::testing::TestWithParam<DH> {};

TEST_P(StandardDH, PoseIsTheDHProduct) {
  const DH& p = GetParam();
  const Robot r = bundled(p.arm);
  std::mt19937 gen(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_q(r, gen);
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 6; ++i) T = T * dh(p.a[i], p.d[i], p.alpha[i], q(i));
    // Same product in a different order of operations: equal to rounding.
    EXPECT_LT((r.pose(q) - T).cwiseAbs().maxCoeff(), 1e-12) << p.arm;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Bundled, StandardDH,
    ::testing::Values(DH{"puma560", {0, 0.4318, 0.0203, 0, 0, 0}, {0, 0, 0.15005, 0.4318, 0, 0},
                         {M_PI / 2, 0, -M_PI / 2, M_PI / 2, -M_PI / 2, 0}},
                      DH{"ur5", {0, -0.425, -0.39225, 0, 0, 0}, {0.089159, 0, 0, 0.10915, 0.09465, 0.0823},
                         {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0}}));

TEST(Kinematics, PlanarArmTipIsTheSumOfLinks) {
  const Robot r = bundled("planar5");
  std::mt19937 gen(17);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_q(r, gen);
    double angle = 0, x = 0, y = 0;
    for (int i = 0; i < 5; ++i) {
      angle += q(i);
      x += std::cos(angle);
      y += std::sin(angle);
    }
    const Eigen::Matrix4d T = r.pose(q);
    EXPECT_NEAR(T(0, 3), x, 1e-12);
    EXPECT_NEAR(T(1, 3), y, 1e-12);
    EXPECT_NEAR(T(2, 3), 0.0, 1e-12);
  }
}

class EveryUrdf : public ::testing::TestWithParam<std::tuple<const char*, const char*, const char*>> {};

TEST_P(EveryUrdf, OnePassEqualsKdl) {
  const auto [file, base, tip] = GetParam();
  const Robot r = Robot::from_urdf_file(file, base, tip);
  std::mt19937 gen(5);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = random_q(r, gen);
    // Same products in another order: rounding only, far below 1e-12 for metre-sized arms.
    EXPECT_LT((r.pose(q, taylorik::Backend::onepass) - r.pose(q, taylorik::Backend::kdl)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((r.jacobian(q, taylorik::Backend::onepass) - r.jacobian(q, taylorik::Backend::kdl)).cwiseAbs().maxCoeff(), 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(
    All, EveryUrdf,
    ::testing::Values(std::make_tuple(TAYLORIK_URDF_DIR "/planar5.urdf", "base_link", "tool0"),
                      std::make_tuple(TAYLORIK_URDF_DIR "/puma560.urdf", "base_link", "tool0"),
                      std::make_tuple(TAYLORIK_URDF_DIR "/ur5.urdf", "base_link", "tool0"),
                      std::make_tuple(TAYLORIK_TEST_DATA_DIR "/features.urdf", "world", "tool0"),
                      std::make_tuple(TAYLORIK_TEST_DATA_DIR "/features.urdf", "l2", "tool0")));

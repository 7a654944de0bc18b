#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "finite_difference.hpp"
#include "taylorik/robot.hpp"

using taylorik::Robot;
using taylorik::testing::finite_difference_jacobian;

namespace {

Robot bundled(const std::string& name) {
  return Robot::from_urdf_file(std::string(TAYLORIK_URDF_DIR) + "/" + name + ".urdf", "base_link", "tool0");
}

Eigen::VectorXd random_q(const Robot& r, std::mt19937& gen) {
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  Eigen::VectorXd q(r.dof());
  for (int i = 0; i < r.dof(); ++i) q(i) = u(gen);
  return q;
}

Eigen::Matrix4d dh(double a, double d, double alpha, double theta) {
  Eigen::Matrix4d T;
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  T << ct, -st * ca, st * sa, a * ct, st, ct * ca, -ct * sa, a * st, 0, sa, ca, d, 0, 0, 0, 1;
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

INSTANTIATE_TEST_SUITE_P(All, BundledArm, ::testing::Values("planar5", "puma560", "ur5"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           return std::string(info.param);
                         });

struct DH {
  const char* arm;
  double a[6], d[6], alpha[6];
};

void PrintTo(const DH& p, std::ostream* os) { *os << p.arm << " (standard DH)"; }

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

INSTANTIATE_TEST_SUITE_P(Bundled, StandardDH,
                         ::testing::Values(DH{"puma560",
                                              {0, 0.4318, 0.0203, 0, 0, 0},
                                              {0, 0, 0.15005, 0.4318, 0, 0},
                                              {M_PI / 2, 0, -M_PI / 2, M_PI / 2, -M_PI / 2, 0}},
                                           DH{"ur5",
                                              {0, -0.425, -0.39225, 0, 0, 0},
                                              {0.089159, 0, 0, 0.10915, 0.09465, 0.0823},
                                              {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0}}),
                         [](const ::testing::TestParamInfo<DH>& info) {
                           return std::string(info.param.arm);
                         });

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

struct Chain {
  const char *name, *file, *base, *tip;
};

void PrintTo(const Chain& c, std::ostream* os) { *os << c.name << " (" << c.base << " -> " << c.tip << ")"; }

class EveryUrdf : public ::testing::TestWithParam<Chain> {};

TEST_P(EveryUrdf, OnePassEqualsKdl) {
  const Chain& c = GetParam();
  const Robot r = Robot::from_urdf_file(c.file, c.base, c.tip);
  std::mt19937 gen(5);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = random_q(r, gen);
    // The same products in another order: a few ulps of the positions. 1e-15 m
    // per metre of chain (the tip's reach at q = 0 bounds the lever arms within
    // a factor of a few); the public arms below include axes near −z (SO-100,
    // Kinova) that once cost 1e-10.
    const double tol =
        1e-15 * (2.0 + 2.0 * r.pose(Eigen::VectorXd::Zero(r.dof())).topRightCorner<3, 1>().norm());
    EXPECT_LE(
        (r.pose(q, taylorik::Backend::onepass) - r.pose(q, taylorik::Backend::kdl)).cwiseAbs().maxCoeff(),
        tol);
    EXPECT_LE((r.jacobian(q, taylorik::Backend::onepass) - r.jacobian(q, taylorik::Backend::kdl))
                  .cwiseAbs()
                  .maxCoeff(),
              tol);
  }
}

#define PUBLIC(file) TAYLORIK_TEST_DATA_DIR "/public/" file
INSTANTIATE_TEST_SUITE_P(
    All, EveryUrdf,
    ::testing::Values(Chain{"planar5", TAYLORIK_URDF_DIR "/planar5.urdf", "base_link", "tool0"},
                      Chain{"puma560", TAYLORIK_URDF_DIR "/puma560.urdf", "base_link", "tool0"},
                      Chain{"ur5", TAYLORIK_URDF_DIR "/ur5.urdf", "base_link", "tool0"},
                      Chain{"panda", TAYLORIK_URDF_DIR "/panda.urdf", "panda_link0", "panda_link8"},
                      Chain{"iiwa14", TAYLORIK_URDF_DIR "/iiwa14.urdf", "iiwa_link_0", "iiwa_link_ee"},
                      Chain{"features", TAYLORIK_TEST_DATA_DIR "/features.urdf", "world", "tool0"},
                      Chain{"features_from_l2", TAYLORIK_TEST_DATA_DIR "/features.urdf", "l2", "tool0"},
                      Chain{"public_so100", PUBLIC("so100.urdf"), "base", "jaw"},
                      Chain{"public_panda", PUBLIC("panda.urdf"), "panda_link0", "panda_link8"},
                      Chain{"public_iiwa14", PUBLIC("iiwa14.urdf"), "base", "iiwa_link_ee"},
                      Chain{"public_ur3e", PUBLIC("ur3e.urdf"), "ur_base_link", "ur_tool0"},
                      Chain{"public_ur10", PUBLIC("ur10.urdf"), "world", "tool0"},
                      Chain{"public_gen3", PUBLIC("gen3.urdf"), "base_link", "end_effector_link"},
                      Chain{"public_j2n6s300", PUBLIC("j2n6s300.urdf"), "base", "j2n6s300_end_effector"},
                      Chain{"public_xarm6", PUBLIC("xarm6.urdf"), "world", "link_tcp"}),
    [](const ::testing::TestParamInfo<Chain>& info) { return std::string(info.param.name); });

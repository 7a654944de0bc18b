// The bundled 7-DOF arms (urdf/panda.urdf, urdf/iiwa14.urdf) against their published
// kinematic parameters: the DH products are written out here from the tables, not read
// from the URDF, so a wrong origin, axis or sign in a file shows up as a pose mismatch.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "finite_difference.hpp"
#include "taylorik/robot.hpp"

using taylorik::Robot;
using taylorik::testing::finite_difference_jacobian;

namespace {

// Standard DH: Rz(theta) Tz(d) Tx(a) Rx(alpha).
Eigen::Matrix4d dh(double a, double d, double alpha, double theta) {
  Eigen::Matrix4d T;
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  T << ct, -st * ca, st * sa, a * ct, st, ct * ca, -ct * sa, a * st, 0, sa, ca, d, 0, 0, 0, 1;
  return T;
}

// Modified (Craig) DH: Rx(alpha) Tx(a) Tz(d) Rz(theta).
Eigen::Matrix4d mdh(double a, double d, double alpha, double theta) {
  Eigen::Matrix4d T;
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  T << ct, -st, 0, a, st * ca, ct * ca, -sa, -d * sa, st * sa, ct * sa, ca, d * ca, 0, 0, 0, 1;
  return T;
}

constexpr double kDeg = M_PI / 180;

enum class Convention { standard, modified };

// One arm as published: DH table, flange offset along the last frame's z, datasheet limits.
struct SevenDof {
  const char* name;
  const char* base;
  const char* tip;
  Convention convention;
  double a[7], d[7], alpha[7];
  double flange;  // extra Tz after the last DH frame (m)
  double lower[7], upper[7];
  const char* joints[7];

  Eigen::Matrix4d dh_pose(const Eigen::VectorXd& q) const {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 7; ++i)
      T = T * (convention == Convention::modified ? mdh(a[i], d[i], alpha[i], q(i))
                                                  : dh(a[i], d[i], alpha[i], q(i)));
    Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
    F(2, 3) = flange;
    return T * F;
  }
};

// Franka's modified DH table (frankaemika.github.io/docs/control_parameters.html), flange
// 0.107 m beyond joint 7; limits from Franka's datasheet.
const SevenDof kPanda{"panda",
                      "panda_link0",
                      "panda_link8",
                      Convention::modified,
                      {0, 0, 0, 0.0825, -0.0825, 0, 0.088},
                      {0.333, 0, 0.316, 0, 0.384, 0, 0},
                      {0, -M_PI / 2, M_PI / 2, M_PI / 2, -M_PI / 2, M_PI / 2, M_PI / 2},
                      0.107,
                      {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973},
                      {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973},
                      {"panda_joint1", "panda_joint2", "panda_joint3", "panda_joint4", "panda_joint5",
                       "panda_joint6", "panda_joint7"}};

// KUKA LBR iiwa 14 R820, standard DH (d7 = 0.126 m is the media flange); limits in degrees
// from KUKA's datasheet.
const SevenDof kIiwa14{
    "iiwa14",
    "iiwa_link_0",
    "iiwa_link_ee",
    Convention::standard,
    {0, 0, 0, 0, 0, 0, 0},
    {0.36, 0, 0.42, 0, 0.40, 0, 0.126},
    {-M_PI / 2, M_PI / 2, M_PI / 2, -M_PI / 2, -M_PI / 2, M_PI / 2, 0},
    0.0,
    {-170 * kDeg, -120 * kDeg, -170 * kDeg, -120 * kDeg, -170 * kDeg, -120 * kDeg, -175 * kDeg},
    {170 * kDeg, 120 * kDeg, 170 * kDeg, 120 * kDeg, 170 * kDeg, 120 * kDeg, 175 * kDeg},
    {"iiwa_joint_1", "iiwa_joint_2", "iiwa_joint_3", "iiwa_joint_4", "iiwa_joint_5", "iiwa_joint_6",
     "iiwa_joint_7"}};

Robot load(const SevenDof& arm) {
  return Robot::from_urdf_file(std::string(TAYLORIK_URDF_DIR) + "/" + arm.name + ".urdf", arm.base, arm.tip);
}

// Uniform within the datasheet limits (not the URDF's: those are under test).
Eigen::VectorXd random_q(const SevenDof& arm, std::mt19937& gen) {
  Eigen::VectorXd q(7);
  for (int i = 0; i < 7; ++i) q(i) = std::uniform_real_distribution<double>(arm.lower[i], arm.upper[i])(gen);
  return q;
}

// Readable test names (Bundled/SevenDofArm.X/panda) and failure messages (GetParam() = panda)
// instead of GoogleTest's byte dumps of the struct.
std::string arm_name(const ::testing::TestParamInfo<SevenDof>& info) { return info.param.name; }
void PrintTo(const SevenDof& arm, std::ostream* os) { *os << arm.name; }

}  // namespace

class SevenDofArm : public ::testing::TestWithParam<SevenDof> {};

TEST_P(SevenDofArm, PoseIsThePublishedDHProduct) {
  const SevenDof& arm = GetParam();
  const Robot r = load(arm);
  ASSERT_EQ(r.dof(), 7);
  std::mt19937 gen(2026);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = random_q(arm, gen);
    const Eigen::Matrix4d T = r.pose(q), D = arm.dh_pose(q);
    // The same rotations and translations multiplied in another grouping (URDF rpy/xyz
    // against DH factors): rounding only, ~10 ε per product of 8 factors for a reach
    // of ~1 m, i.e. ~1e-15; 1e-12 leaves margin and a wrong parameter (>= 1e-4) shows.
    EXPECT_LT((T.topRightCorner<3, 1>() - D.topRightCorner<3, 1>()).cwiseAbs().maxCoeff(), 1e-12)
        << arm.name << " position at q = " << q.transpose();
    EXPECT_LT((T.topLeftCorner<3, 3>() - D.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(), 1e-12)
        << arm.name << " rotation at q = " << q.transpose();
  }
}

TEST_P(SevenDofArm, JacobianMatchesCentralDifferencesOfPose) {
  const SevenDof& arm = GetParam();
  const Robot r = load(arm);
  std::mt19937 gen(7);
  // ε = 1e-6: truncation O(ε²)·|f'''| ≈ 1e-12, rounding ≈ 1e-16·|p|/ε ≈ 1e-10 for a
  // reach of ~1 m, so 1e-8 leaves margin and still catches a wrong column.
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = random_q(arm, gen);
    const taylorik::Jacobian J = r.jacobian(q);
    const taylorik::Jacobian Jfd = finite_difference_jacobian(r, q, 1e-6);
    EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-8) << arm.name << " at q = " << q.transpose();
  }
}

TEST_P(SevenDofArm, NamesAndLimitsAreTheDatasheets) {
  const SevenDof& arm = GetParam();
  const Robot r = load(arm);
  EXPECT_EQ(r.base(), arm.base);
  EXPECT_EQ(r.tip(), arm.tip);
  ASSERT_EQ(r.joint_names().size(), 7u);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(r.joint_names()[i], arm.joints[i]);
    // The URDF holds the datasheet values as decimals that round-trip to the nearest
    // double (Panda: as printed; iiwa: deg·π/180 to 16-17 digits), so they read back
    // to within the last bit or two: EXPECT_DOUBLE_EQ (4 ulp).
    EXPECT_DOUBLE_EQ(r.lower()(i), arm.lower[i]) << arm.name << " joint " << i + 1;
    EXPECT_DOUBLE_EQ(r.upper()(i), arm.upper[i]) << arm.name << " joint " << i + 1;
  }
}

INSTANTIATE_TEST_SUITE_P(Bundled, SevenDofArm, ::testing::Values(kPanda, kIiwa14), arm_name);

TEST(SevenDof, Iiwa14PointsStraightUpAtZero) {
  const Robot r = load(kIiwa14);
  const Eigen::Matrix4d T = r.pose(Eigen::VectorXd::Zero(7));
  // 0.36 + 0.42 + 0.40 + 0.126 m; the sum and the products with cos 0 = 1 are exact to rounding.
  EXPECT_LT((T.topRightCorner<3, 1>() - Eigen::Vector3d(0, 0, 1.306)).cwiseAbs().maxCoeff(), 1e-15);
  // sin(±π/2)·cos(±π/2) products leave ~1e-16 in the rotation.
  EXPECT_LT((T.topLeftCorner<3, 3>() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(SevenDof, PandaFlangeAtZeroIsFrankas) {
  // Franka's zero pose: flange at (a4 + a5 + a7, 0, d1 + d3 + d5 - d_F) = (0.088, 0, 0.926),
  // pointing down (z_F = -z_0), x_F = x_0.
  const Robot r = load(kPanda);
  const Eigen::Matrix4d T = r.pose(Eigen::VectorXd::Zero(7));
  EXPECT_LT((T.topRightCorner<3, 1>() - Eigen::Vector3d(0.088, 0, 0.926)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((T.topLeftCorner<3, 3>() - Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix())
                .cwiseAbs()
                .maxCoeff(),
            1e-15);
}

// The one-pass kinematics against KDL's solvers for joint axes pointing over
// the whole sphere, including ±z exactly and ±z perturbed by 1e-3 … 1e-9 rad:
// the directions where a rotation taking z to the axis is hardest to build
// precisely (an axis flipped by rpy ≈ π is a common CAD export).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "taylorik/robot.hpp"

using taylorik::Backend;
using taylorik::Robot;

namespace {

struct Axis {
  std::string name;
  double rpy[3];  // the joint origin's orientation
  double xyz[3];  // the <axis> element
};

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// base -> (revolute or prismatic joint with the given origin and axis) -> l1
// -> fixed joint with a slanted offset -> tool: a lever arm on both sides.
std::string one_joint_urdf(const Axis& a, const char* type) {
  return std::string("<robot name='t'><link name='base'/><link name='l1'/><link name='tool'/>") +
         "<joint name='j' type='" + type + "'><parent link='base'/><child link='l1'/>" +
         "<origin xyz='0.3 -0.2 0.5' rpy='" + num(a.rpy[0]) + " " + num(a.rpy[1]) + " " + num(a.rpy[2]) +
         "'/><axis xyz='" + num(a.xyz[0]) + " " + num(a.xyz[1]) + " " + num(a.xyz[2]) +
         "'/><limit lower='-3' upper='3' effort='1' velocity='1'/></joint>" +
         "<joint name='f' type='fixed'><parent link='l1'/><child link='tool'/>" +
         "<origin xyz='0.2 0.1 -0.4' rpy='0.3 -0.2 0.1'/></joint></robot>";
}

std::vector<Axis> axes() {
  const double pi = M_PI;
  std::vector<Axis> out = {{"plus_z", {0, 0, 0}, {0, 0, 1}},
                           {"minus_z_by_axis", {0, 0, 0}, {0, 0, -1}},
                           {"minus_z_by_pitch_pi", {0, pi, 0}, {0, 0, 1}},
                           {"minus_z_by_roll_pi", {pi, 0, 0}, {0, 0, 1}},
                           {"pitch_3_14158", {0, 3.14158, 0}, {0, 0, 1}},
                           {"roll_3_14159", {3.14159, 0, 0}, {0, 0, 1}},
                           {"pitch_3_14", {0, 3.14, 0}, {0, 0, 1}},
                           {"roll_3_141", {3.141, 0, 0}, {0, 0, 1}},
                           {"x", {0, 0, 0}, {1, 0, 0}},
                           {"minus_y", {0, 0, 0}, {0, -1, 0}}};
  for (double d : {1e-3, 1e-5, 1e-7, 1e-9}) {
    char e[16];
    std::snprintf(e, sizeof e, "%g", d);
    out.push_back({std::string("pitch_pi_minus_") + e, {0, pi - d, 0}, {0, 0, 1}});
    out.push_back({std::string("roll_pi_minus_") + e, {pi - d, 0, 0}, {0, 0, 1}});
    out.push_back({std::string("roll_") + e, {d, 0, 0}, {0, 0, 1}});
    out.push_back({std::string("axis_near_minus_z_") + e, {0, 0, 0}, {d, 0, -1}});
    out.push_back({std::string("axis_near_plus_z_") + e, {0, 0, 0}, {0, d, 1}});
  }
  // and directions spread over the sphere
  std::mt19937 gen(11);
  std::normal_distribution<double> g;
  for (int i = 0; i < 40; ++i) {
    out.push_back({"random_" + std::to_string(i), {g(gen), g(gen), g(gen)}, {g(gen), g(gen), g(gen)}});
  }
  for (Axis& a : out) {
    for (char& c : a.name) {
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    }
  }
  return out;
}

// gtest prints a failing parameter with this instead of its bytes
void PrintTo(const Axis& a, std::ostream* os) {
  *os << a.name << " (rpy " << a.rpy[0] << " " << a.rpy[1] << " " << a.rpy[2] << ", axis " << a.xyz[0] << " "
      << a.xyz[1] << " " << a.xyz[2] << ")";
}

class AxisDirection : public ::testing::TestWithParam<Axis> {};

// Both compute the same products of a few rotations about a metre of lever:
// equal to a few ulps of the positions, 1e-15 m (scaled by 1 + the tool's
// distance from the base, ≈ 1 m here). Before the fix this was 1e-10 near −z.
void expect_onepass_equals_kdl(const Robot& r) {
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(1);
    q(0) = trial == 0 ? 0.0 : u(gen);
    const Eigen::Matrix4d Tk = r.pose(q, Backend::kdl), To = r.pose(q, Backend::onepass);
    const double tol = 1e-15 * (1.0 + Tk.topRightCorner<3, 1>().norm());
    EXPECT_LE((To - Tk).cwiseAbs().maxCoeff(), tol) << "q = " << q(0);
    EXPECT_LE((r.jacobian(q, Backend::onepass) - r.jacobian(q, Backend::kdl)).cwiseAbs().maxCoeff(), tol)
        << "q = " << q(0);
  }
}

}  // namespace

TEST_P(AxisDirection, RevoluteOnePassEqualsKdl) {
  expect_onepass_equals_kdl(Robot::from_urdf_string(one_joint_urdf(GetParam(), "revolute"), "base", "tool"));
}

TEST_P(AxisDirection, PrismaticOnePassEqualsKdl) {
  expect_onepass_equals_kdl(Robot::from_urdf_string(one_joint_urdf(GetParam(), "prismatic"), "base", "tool"));
}

INSTANTIATE_TEST_SUITE_P(Sphere, AxisDirection, ::testing::ValuesIn(axes()),
                         [](const ::testing::TestParamInfo<Axis>& info) { return info.param.name; });

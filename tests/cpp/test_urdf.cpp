#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <functional>
#include <random>

#include "taylorik/errors.hpp"
#include "taylorik/robot.hpp"

using taylorik::Robot;

namespace {

const std::string kFeatures = std::string(TAYLORIK_TEST_DATA_DIR) + "/features.urdf";

// URDF origin: translate by xyz, then rotate by rpy = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Isometry3d origin(double x, double y, double z, double r, double p, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Eigen::Vector3d(x, y, z));
  T.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()));
  return T;
}

Eigen::Isometry3d turn(const Eigen::Vector3d& axis, double q) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(q, axis.normalized()));
}

Eigen::Isometry3d slide(const Eigen::Vector3d& axis, double q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(axis * q);
  return T;
}

// features.urdf's world -> tool0, written out from the file by hand.
Eigen::Matrix4d features_pose(const Eigen::VectorXd& q) {
  const Eigen::Isometry3d T = origin(0.5, -0.25, 0, 0, 0, 0.7) * origin(0.1, 0.2, 0.3, 0.1, -0.2, 0.3) *
                              origin(0, 0, 0.4, 0, 0.5, 0) * turn(Eigen::Vector3d::UnitZ(), q(0)) *
                              origin(0.3, 0, 0, 0.2, 0, 0.1) * turn(Eigen::Vector3d::UnitY(), q(1)) *
                              origin(0, 0.1, 0.2, 0, 0, 0) * slide(Eigen::Vector3d::UnitX(), q(2)) *
                              origin(0.2, 0, 0, -0.3, 0.4, 0.5) * turn(Eigen::Vector3d(0, 0.6, 0.8), q(3)) *
                              origin(0.05, 0, 0.1, 0, 0, 1.0);
  return T.matrix();
}

template <class E>
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "<no exception>";
}

}  // namespace

TEST(Urdf, LoadsRealWorldFeaturesAndMatchesHandWrittenPose) {
  const Robot r = Robot::from_urdf_file(kFeatures, "world", "tool0");
  ASSERT_EQ(r.dof(), 4);
  EXPECT_EQ(r.joint_names(), (std::vector<std::string>{"j1", "j2", "j3", "j4"}));
  EXPECT_EQ(r.lower()(0), -2.5);
  EXPECT_TRUE(std::isinf(r.lower()(1)) && r.lower()(1) < 0);  // continuous
  EXPECT_TRUE(std::isinf(r.upper()(1)) && r.upper()(1) > 0);
  EXPECT_EQ(r.upper()(2), 0.5);
  EXPECT_EQ(r.source(), kFeatures);
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(4);
    for (int i = 0; i < 4; ++i) q(i) = u(gen);
    // Products of a dozen rotations: equal to rounding.
    EXPECT_LT((r.pose(q) - features_pose(q)).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Urdf, ChainMayStartBelowTheRoot) {
  const Robot r = Robot::from_urdf_file(kFeatures, "l2", "tool0");
  EXPECT_EQ(r.dof(), 2);
  EXPECT_EQ(r.joint_names().front(), "j3");
}

TEST(Urdf, StringAndFileGiveTheSameRobot) {
  std::ifstream in(kFeatures);
  const std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const Robot a = Robot::from_urdf_string(xml, "world", "tool0");
  const Robot b = Robot::from_urdf_file(kFeatures, "world", "tool0");
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(4, 0.3);
  EXPECT_EQ(a.pose(q), b.pose(q));
  EXPECT_EQ(a.source(), "");
}

TEST(Urdf, BadInputsThrowNamedErrors) {
  EXPECT_THROW(Robot::from_urdf_file("/nonexistent/arm.urdf", "a", "b"), taylorik::UrdfFileNotFound);
  struct Case {
    const char *base, *tip, *message;
  };
  for (const Case& c :
       {Case{"world", "nope", "tip link 'nope' is not in the URDF; its links are: base_link, camera, finger"},
        Case{"tool0", "l2", "is not below base link"}, Case{"base_link", "camera", "no movable joint"},
        Case{"l4", "finger", "mimic"}, Case{"world", "free_body", "floating"}}) {
    const std::string what =
        message_of<taylorik::UrdfError>([&] { Robot::from_urdf_file(kFeatures, c.base, c.tip); });
    EXPECT_NE(what.find(c.message), std::string::npos) << c.base << " -> " << c.tip << ": " << what;
  }
  EXPECT_NE(message_of<taylorik::UrdfError>([] {
              Robot::from_urdf_string("not xml at all <", "a", "b");
            }).find("urdfdom rejected the URDF"),
            std::string::npos);
  EXPECT_THROW(Robot::from_urdf_string("<?xml version=\"1.0\"?><html/>", "a", "b"), taylorik::UrdfError);
  EXPECT_THROW(Robot(Robot::from_urdf_file(kFeatures, "world", "tool0")).pose(Eigen::VectorXd::Zero(3)),
               taylorik::InvalidArgument);
}

TEST(Urdf, DirectoryIsNotAUrdfFile) {
  EXPECT_THROW(Robot::from_urdf_file(TAYLORIK_TEST_DATA_DIR, "a", "b"), taylorik::UrdfFileNotFound);
}

namespace {

std::string links_and_joints(const std::vector<std::pair<std::string, std::string>>& joints,
                             const std::vector<std::string>& links) {
  std::string xml = "<robot name='t'>";
  for (const auto& l : links) xml += "<link name='" + l + "'/>";
  int i = 0;
  for (const auto& [parent, child] : joints) {
    xml += "<joint name='j" + std::to_string(i++) + "' type='continuous'><parent link='" + parent +
           "'/><child link='" + child + "'/><axis xyz='0 0 1'/></joint>";
  }
  return xml + "</robot>";
}

}  // namespace

TEST(Urdf, DeepNestingIsRefusedBeforeParsing) {
  // TinyXML's recursive parser overflows the stack at ~40,000 levels.
  std::string deep = "<robot name='t'><link name='a'/>";
  for (int i = 0; i < 50000; ++i) deep += "<x>";
  for (int i = 0; i < 50000; ++i) deep += "</x>";
  deep += "</robot>";
  EXPECT_NE(message_of<taylorik::UrdfError>([&] {
              Robot::from_urdf_string(deep, "a", "a");
            }).find("nests elements more than 1000 deep"),
            std::string::npos);
  // tags inside comments, CDATA and attribute values do not count
  std::string commented = links_and_joints({{"a", "b"}}, {"a", "b"});
  std::string noise = "<!--";
  for (int i = 0; i < 2000; ++i) noise += "<x>";
  noise += "--><![CDATA[<y><y><y>]]>";
  commented.insert(commented.find("<link"), noise);
  EXPECT_EQ(Robot::from_urdf_string(commented, "a", "b").dof(), 1);
}

TEST(Urdf, CycleAwayFromTheRootIsAnError) {
  // root -> a; b -> c -> b is a cycle that urdfdom's root search does not see
  const std::string xml = links_and_joints({{"root", "a"}, {"b", "c"}, {"c", "b"}}, {"root", "a", "b", "c"});
  const std::string what =
      message_of<taylorik::UrdfError>([&] { Robot::from_urdf_string(xml, "root", "b"); });
  EXPECT_NE(what.find("cycle"), std::string::npos) << what;
}

TEST(Urdf, LinkWithTwoParentJointsIsAnError) {
  const std::string xml = links_and_joints({{"root", "a"}, {"root", "b"}, {"a", "b"}}, {"root", "a", "b"});
  const std::string what =
      message_of<taylorik::UrdfError>([&] { Robot::from_urdf_string(xml, "root", "b"); });
  EXPECT_NE(what.find("link 'b' is the child of two joints"), std::string::npos) << what;
}

TEST(Urdf, LongChainLoadsForKdlAndNamesTheLimitForOnePass) {
  std::vector<std::string> links{"l0"};
  std::vector<std::pair<std::string, std::string>> joints;
  for (int i = 1; i <= 70; ++i) {
    links.push_back("l" + std::to_string(i));
    joints.emplace_back(links[i - 1], links[i]);
  }
  const Robot r = Robot::from_urdf_string(links_and_joints(joints, links), "l0", "l70");
  EXPECT_EQ(r.dof(), 70);
  EXPECT_TRUE(r.pose(Eigen::VectorXd::Zero(70), taylorik::Backend::kdl).allFinite());
  const std::string what = message_of<taylorik::InvalidArgument>([&] { r.pose(Eigen::VectorXd::Zero(70)); });
  EXPECT_NE(what.find("use backend = 'kdl'"), std::string::npos) << what;
}

TEST(Urdf, VelocityLimitsAreRead) {
  const Robot r =
      Robot::from_urdf_file(std::string(TAYLORIK_URDF_DIR) + "/puma560.urdf", "base_link", "tool0");
  ASSERT_EQ(r.max_velocity().size(), 6);
  EXPECT_TRUE((r.max_velocity().array() > 0).all());
}

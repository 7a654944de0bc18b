// Debian's kdl_parser pulls in ROS 1, so the urdfdom -> KDL conversion is done
// here. It walks from the tip up to the base, which both checks that the tip
// lies below the base and yields the chain KDL::Tree::getChain would give.
#include "urdf_chain.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>

#include "taylorik/errors.hpp"

namespace taylorik::detail {
namespace {

// urdfdom reports problems through console_bridge, a process-wide logger.
// While it parses, its messages go here instead of the console, so that they
// can be put in the exception; the mutex keeps concurrent parses apart.
class CapturedLog : public console_bridge::OutputHandler {
 public:
  CapturedLog() : lock_(mutex()) { console_bridge::useOutputHandler(this); }
  ~CapturedLog() override { console_bridge::restorePreviousOutputHandler(); }
  void log(const std::string& text, console_bridge::LogLevel level, const char*,
           int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      if (!text_.empty()) text_ += "; ";
      text_ += text;
    }
  }
  const std::string& text() const { return text_; }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  std::string text_;
};

KDL::Frame to_kdl(const urdf::Pose& p) {
  return KDL::Frame(
      KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
      KDL::Vector(p.position.x, p.position.y, p.position.z));
}

std::string link_list(const urdf::ModelInterface& model) {
  std::vector<std::string> names;
  for (const auto& kv : model.links_) names.push_back(kv.first);
  std::sort(names.begin(), names.end());
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// One joint of the chain as a KDL segment named after its child link.
KDL::Segment to_segment(const urdf::Joint& joint) {
  const KDL::Frame origin = to_kdl(joint.parent_to_joint_origin_transform);
  const KDL::Vector axis(joint.axis.x, joint.axis.y, joint.axis.z);
  const bool movable = joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS ||
                       joint.type == urdf::Joint::PRISMATIC;
  const double norm = std::hypot(joint.axis.x, joint.axis.y, joint.axis.z);
  if (movable && !(norm > 1e-9 && std::isfinite(norm))) {
    throw UrdfError("joint '" + joint.name + "' has axis (" + std::to_string(joint.axis.x) + ", " +
                    std::to_string(joint.axis.y) + ", " + std::to_string(joint.axis.z) +
                    "): a movable joint's axis must be a finite, non-zero vector");
  }
  switch (joint.type) {
    case urdf::Joint::FIXED:
      return KDL::Segment(joint.child_link_name, KDL::Joint(joint.name, KDL::Joint::Fixed),
                          origin);
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      return KDL::Segment(joint.child_link_name,
                          KDL::Joint(joint.name, origin.p, origin.M * axis, KDL::Joint::RotAxis),
                          origin);
    case urdf::Joint::PRISMATIC:
      return KDL::Segment(joint.child_link_name,
                          KDL::Joint(joint.name, origin.p, origin.M * axis, KDL::Joint::TransAxis),
                          origin);
    case urdf::Joint::FLOATING:
      throw UrdfError("joint '" + joint.name +
                      "' is floating: floating joints are not supported on the chain "
                      "(supported: revolute, continuous, prismatic, fixed)");
    case urdf::Joint::PLANAR:
      throw UrdfError("joint '" + joint.name +
                      "' is planar: planar joints are not supported on the chain "
                      "(supported: revolute, continuous, prismatic, fixed)");
    default:
      throw UrdfError("joint '" + joint.name +
                      "' has an unknown type (supported: revolute, continuous, prismatic, fixed)");
  }
}

}  // namespace

UrdfChain read_urdf_chain(const std::string& xml, const std::string& base,
                          const std::string& tip) {
  urdf::ModelInterfaceSharedPtr model;
  {
    CapturedLog log;
    try {
      model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      throw UrdfError(std::string("urdfdom rejected the URDF: ") + e.what());
    }
    if (!model) {
      throw UrdfError("urdfdom rejected the URDF: " +
                      (log.text().empty() ? std::string("no reason given") : log.text()));
    }
  }
  for (const auto* name : {&base, &tip}) {
    if (!model->getLink(*name)) {
      throw UrdfError(std::string(name == &base ? "base" : "tip") + " link '" + *name +
                      "' is not in the URDF; its links are: " + link_list(*model));
    }
  }

  // Joints from tip up to base; reaching the root first means tip is not below base.
  std::vector<const urdf::Joint*> joints;
  for (auto link = model->getLink(tip); link->name != base;) {
    const auto& joint = link->parent_joint;
    if (!joint) {
      throw UrdfError("tip link '" + tip + "' is not below base link '" + base +
                      "' in the URDF tree: choose a base that is an ancestor of the tip");
    }
    joints.push_back(joint.get());
    link = model->getLink(joint->parent_link_name);
  }
  std::reverse(joints.begin(), joints.end());

  UrdfChain out;
  for (const urdf::Joint* joint : joints) {
    if (joint->mimic) {
      throw UrdfError("joint '" + joint->name + "' mimics joint '" + joint->mimic->joint_name +
                      "': mimic joints are not supported on the chain");
    }
    out.chain.addSegment(to_segment(*joint));
    if (joint->type == urdf::Joint::FIXED) continue;
    out.joint_names.push_back(joint->name);
    const bool limited = joint->type != urdf::Joint::CONTINUOUS && joint->limits;
    if (limited && !(joint->limits->lower <= joint->limits->upper)) {
      throw UrdfError("joint '" + joint->name + "' has limits lower = " +
                      std::to_string(joint->limits->lower) + " > upper = " +
                      std::to_string(joint->limits->upper) + ": need lower <= upper");
    }
    const double inf = std::numeric_limits<double>::infinity();
    out.lower.push_back(limited ? joint->limits->lower : -inf);
    out.upper.push_back(limited ? joint->limits->upper : inf);
  }
  if (out.joint_names.empty()) {
    throw UrdfError("the chain from base link '" + base + "' to tip link '" + tip +
                    "' has no movable joint (revolute, continuous or prismatic)");
  }
  return out;
}

}  // namespace taylorik::detail

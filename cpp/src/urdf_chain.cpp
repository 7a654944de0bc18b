// Debian's kdl_parser pulls in ROS 1, so the urdfdom -> KDL conversion is done
// here. It walks from the tip up to the base, which both checks that the tip
// lies below the base and yields the chain KDL::Tree::getChain would give.
#include "urdf_chain.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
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
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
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
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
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
      return KDL::Segment(joint.child_link_name, KDL::Joint(joint.name, KDL::Joint::Fixed), origin);
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      return KDL::Segment(joint.child_link_name,
                          KDL::Joint(joint.name, origin.p, origin.M * axis, KDL::Joint::RotAxis), origin);
    case urdf::Joint::PRISMATIC:
      return KDL::Segment(joint.child_link_name,
                          KDL::Joint(joint.name, origin.p, origin.M * axis, KDL::Joint::TransAxis), origin);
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

// Deepest element nesting in the XML text, counted up to `limit` + 1. A
// lexical scan, not a parser: it skips comments, CDATA, processing
// instructions and declarations, and quoted attribute values, which is all it
// needs to see the tags. TinyXML (under urdfdom) parses recursively and
// overflows the stack at ~40,000 levels, so depth is checked before parsing.
int element_depth(const std::string& xml, int limit) {
  int depth = 0, deepest = 0;
  const std::size_t n = xml.size();
  auto skip_past = [&](std::size_t from, const char* end) {
    const std::size_t at = xml.find(end, from);
    return at == std::string::npos ? n : at + std::strlen(end);
  };
  for (std::size_t i = xml.find('<'); i < n; i = xml.find('<', i)) {
    if (xml.compare(i, 4, "<!--") == 0) {
      i = skip_past(i + 4, "-->");
    } else if (xml.compare(i, 9, "<![CDATA[") == 0) {
      i = skip_past(i + 9, "]]>");
    } else if (i + 1 < n && (xml[i + 1] == '?' || xml[i + 1] == '!')) {
      i = skip_past(i + 2, ">");
    } else if (i + 1 < n && xml[i + 1] == '/') {
      depth = std::max(0, depth - 1);
      i = skip_past(i + 2, ">");
    } else {
      // a start tag: find its end outside quoted attribute values
      char quote = 0;
      std::size_t j = i + 1;
      for (; j < n; ++j) {
        const char ch = xml[j];
        if (quote) {
          if (ch == quote) quote = 0;
        } else if (ch == '"' || ch == '\'') {
          quote = ch;
        } else if (ch == '>') {
          break;
        }
      }
      const bool self_closing = j < n && xml[j - 1] == '/';
      if (!self_closing && ++depth > deepest) {
        deepest = depth;
        if (deepest > limit) return deepest;
      }
      i = j;
    }
  }
  return deepest;
}

// urdfdom links each child to its parent joint and says nothing when a link
// is the child of two joints (the last wins) or when the links form a cycle
// that does not pass through the root (every link of it has a parent).
void check_link_graph(const urdf::ModelInterface& model) {
  std::map<std::string, std::string> parent_joint_of;  // child link -> joint
  for (const auto& [name, joint] : model.joints_) {
    const auto [it, fresh] = parent_joint_of.emplace(joint->child_link_name, name);
    if (!fresh) {
      throw UrdfError("link '" + joint->child_link_name + "' is the child of two joints, '" + it->second +
                      "' and '" + name + "': a URDF is a tree, each link has at most one parent joint");
    }
  }
  // Walking up from any link must reach a link without a parent within as
  // many steps as there are links; otherwise the walk is in a cycle.
  const std::size_t links = model.links_.size();
  for (const auto& [start, link_ptr] : model.links_) {
    std::string at = start;
    std::vector<std::string> walked;
    for (std::size_t steps = 0;; ++steps) {
      const auto p = parent_joint_of.find(at);
      if (p == parent_joint_of.end()) break;
      if (steps > links) {
        // the cycle is the tail of the walk from the first repeated link
        const auto first = std::find(walked.begin(), walked.end(), at);
        std::string cycle;
        for (auto k = first; k != walked.end(); ++k) cycle += *k + " -> ";
        throw UrdfError("the links form a cycle (" + cycle + at + "): a URDF must be a tree");
      }
      walked.push_back(at);
      at = model.joints_.at(p->second)->parent_link_name;
    }
  }
}

}  // namespace

UrdfChain read_urdf_chain(const std::string& xml, const std::string& base, const std::string& tip) {
  constexpr int kMaxDepth = 1000;  // a URDF nests about five deep
  if (element_depth(xml, kMaxDepth) > kMaxDepth) {
    throw UrdfError("the XML nests elements more than " + std::to_string(kMaxDepth) +
                    " deep; a URDF nests about five deep (refused before parsing: the XML "
                    "parser is recursive)");
  }
  urdf::ModelInterfaceSharedPtr model;
  // urdfdom's links own their children by shared_ptr: links in a cycle would
  // own each other and outlive the model (LeakSanitizer saw it). Cut the
  // ownership when the model goes, whatever the URDF held.
  struct CutChildren {
    urdf::ModelInterfaceSharedPtr& model;
    ~CutChildren() {
      if (!model) return;
      for (auto& entry : model->links_) {
        entry.second->child_links.clear();
        entry.second->child_joints.clear();
      }
    }
  } cut{model};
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
  check_link_graph(*model);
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
      throw UrdfError("joint '" + joint->name +
                      "' has limits lower = " + std::to_string(joint->limits->lower) +
                      " > upper = " + std::to_string(joint->limits->upper) + ": need lower <= upper");
    }
    const double inf = std::numeric_limits<double>::infinity();
    out.lower.push_back(limited ? joint->limits->lower : -inf);
    out.upper.push_back(limited ? joint->limits->upper : inf);
    // urdfdom reads an absent velocity as 0; no joint of a real arm has a zero
    // speed limit, so 0 (or less) means "not given".
    const double v = joint->limits ? joint->limits->velocity : 0.0;
    out.max_velocity.push_back(v > 0.0 && std::isfinite(v) ? v : inf);
  }
  if (out.joint_names.empty()) {
    throw UrdfError("the chain from base link '" + base + "' to tip link '" + tip +
                    "' has no movable joint (revolute, continuous or prismatic)");
  }
  return out;
}

}  // namespace taylorik::detail

#include "taylorik/robot.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/jntarray.hpp>
#include <optional>
#include <sstream>

#include "taylorik/errors.hpp"
#include "taylorik/workspace.hpp"
#include "urdf_chain.hpp"

namespace taylorik {

struct Robot::Data {
  explicit Data(KDL::Chain c) : chain(std::move(c)) {
    // A chain longer than the one-pass kinematics take still loads: KDL's
    // solvers (backend kdl) have no such limit.
    if (chain.getNrOfJoints() <= static_cast<unsigned>(FlatChain::kMaxJoints)) flat.emplace(chain);
  }
  KDL::Chain chain;
  std::optional<FlatChain> flat;
  std::vector<std::string> joint_names;
  Eigen::VectorXd lower, upper, max_velocity;
  std::string base, tip, source;
};

Robot::Robot(std::shared_ptr<const Data> data) : data_(std::move(data)) {}

Robot Robot::from_urdf_string(const std::string& xml, const std::string& base, const std::string& tip) {
  detail::UrdfChain c = detail::read_urdf_chain(xml, base, tip);
  auto d = std::make_shared<Data>(std::move(c.chain));
  d->joint_names = std::move(c.joint_names);
  d->lower = Eigen::Map<const Eigen::VectorXd>(c.lower.data(), c.lower.size());
  d->upper = Eigen::Map<const Eigen::VectorXd>(c.upper.data(), c.upper.size());
  d->max_velocity = Eigen::Map<const Eigen::VectorXd>(c.max_velocity.data(), c.max_velocity.size());
  d->base = base;
  d->tip = tip;
  return Robot(std::move(d));
}

Robot Robot::from_urdf_file(const std::string& path, const std::string& base, const std::string& tip) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw UrdfFileNotFound("URDF file '" + path + "' does not exist or is not a regular file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UrdfFileNotFound("URDF file '" + path + "' cannot be read");
  std::ostringstream xml;
  xml << in.rdbuf();
  auto d = [&] {
    try {
      return std::make_shared<Data>(*from_urdf_string(xml.str(), base, tip).data_);
    } catch (const UrdfError& e) {
      throw UrdfError("URDF file '" + path + "': " + e.what());
    }
  }();
  d->source = path;
  return Robot(std::move(d));
}

int Robot::dof() const { return static_cast<int>(data_->joint_names.size()); }
const std::vector<std::string>& Robot::joint_names() const { return data_->joint_names; }
const Eigen::VectorXd& Robot::lower() const { return data_->lower; }
const Eigen::VectorXd& Robot::upper() const { return data_->upper; }
const Eigen::VectorXd& Robot::max_velocity() const { return data_->max_velocity; }
const std::string& Robot::base() const { return data_->base; }
const std::string& Robot::tip() const { return data_->tip; }
const std::string& Robot::source() const { return data_->source; }
const KDL::Chain& Robot::chain() const { return data_->chain; }
const FlatChain& Robot::flat_chain() const {
  if (!data_->flat) {
    throw InvalidArgument("the chain has " + std::to_string(dof()) + " movable joints, more than the " +
                          std::to_string(FlatChain::kMaxJoints) +
                          " the one-pass kinematics take (their scratch lives on the stack): "
                          "use backend = 'kdl'");
  }
  return *data_->flat;
}

void Robot::check_configuration(const Eigen::Ref<const Eigen::VectorXd>& q, const std::string& name) const {
  if (q.size() != dof()) {
    throw InvalidArgument(name + " has " + std::to_string(q.size()) +
                          " entries; this robot has dof = " + std::to_string(dof()));
  }
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    if (!std::isfinite(q(i))) {
      throw InvalidArgument(name + "[" + std::to_string(i) + "] is " + std::to_string(q(i)) +
                            ": joint values must be finite");
    }
  }
}

Eigen::Matrix4d Robot::pose(const Eigen::Ref<const Eigen::VectorXd>& q, Backend backend) const {
  check_configuration(q);
  Workspace k(*this, backend);
  k.update(q.data());
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = k.rotation();
  T.topRightCorner<3, 1>() = k.position();
  return T;
}

Jacobian Robot::jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Backend backend) const {
  check_configuration(q);
  Workspace k(*this, backend);
  k.update(q.data());
  return k.jacobian();
}

Eigen::Matrix<double, Eigen::Dynamic, 3> Robot::link_positions(
    const Eigen::Ref<const Eigen::VectorXd>& q) const {
  check_configuration(q);
  const KDL::Chain chain = data_->chain;  // a copy: KDL joints cache poses (see kinematics.cpp)
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::JntArray jq(chain.getNrOfJoints());
  jq.data = q;
  Eigen::Matrix<double, Eigen::Dynamic, 3> out(chain.getNrOfSegments() + 1, 3);
  out.row(0).setZero();
  KDL::Frame frame;
  for (unsigned int s = 1; s <= chain.getNrOfSegments(); ++s) {
    fk.JntToCart(jq, frame, static_cast<int>(s));
    for (int i = 0; i < 3; ++i) out(s, i) = frame.p(i);
  }
  return out;
}

}  // namespace taylorik

#include "taylorik/workspace.hpp"

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>

namespace taylorik {

// KDL::Joint caches its last pose in mutable members, so a chain evaluated
// from two threads races: each Workspace's solvers work on their own copy.
struct Workspace::Solvers {
  explicit Solvers(const KDL::Chain& shared)
      : chain(shared), fk(chain), jac(chain), q(chain.getNrOfJoints()), J(chain.getNrOfJoints()) {}
  KDL::Chain chain;
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jac;
  KDL::JntArray q;
  KDL::Jacobian J;
  KDL::Frame frame;
};

Workspace::Workspace(const Robot& robot, Backend backend)
    : robot_(&robot),
      backend_(backend),
      flat_(backend == Backend::onepass ? &robot.flat_chain() : nullptr),
      solvers_(backend == Backend::kdl ? std::make_unique<Solvers>(robot.chain()) : nullptr),
      position_(Eigen::Vector3d::Zero()),
      rotation_(Eigen::Matrix3d::Identity()),
      jacobian_(Jacobian::Zero(6, robot.dof())),
      linear_only_(Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, robot.dof())) {}

Workspace::~Workspace() = default;
Workspace::Workspace(Workspace&&) noexcept = default;

void Workspace::update(const double* q, bool rotation) {
  full_ = rotation || !flat_;
  if (flat_) {
    if (rotation) {
      flat_->evaluate(q, position_, rotation_, jacobian_.data());
    } else {
      flat_->position_jacobian(q, position_, linear_only_.data());
    }
    return;
  }
  Solvers& s = *solvers_;
  s.q.data = Eigen::Map<const Eigen::VectorXd>(q, robot_->dof());
  s.fk.JntToCart(s.q, s.frame);
  s.jac.JntToJac(s.q, s.J);
  for (int i = 0; i < 3; ++i) {
    position_(i) = s.frame.p(i);
    for (int j = 0; j < 3; ++j) rotation_(i, j) = s.frame.M(i, j);
  }
  jacobian_ = s.J.data;
}

Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>, 0, Eigen::OuterStride<>> Workspace::linear()
    const {
  if (full_) return {jacobian_.data(), 3, jacobian_.cols(), Eigen::OuterStride<>(6)};
  return {linear_only_.data(), 3, linear_only_.cols(), Eigen::OuterStride<>(3)};
}

Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>, 0, Eigen::OuterStride<>> Workspace::angular()
    const {
  return {jacobian_.data() + 3, 3, jacobian_.cols(), Eigen::OuterStride<>(6)};
}

}  // namespace taylorik

#include "taylorik/kinematics.hpp"

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>

namespace taylorik {

// KDL::Joint caches its last pose in mutable members, so a chain evaluated
// from two threads races. Each Kinematics therefore works on its own copy of
// the Robot's chain, which its solvers (holding references) are built on.
struct Kinematics::Solvers {
  explicit Solvers(const KDL::Chain& shared)
      : chain(shared), fk(chain), jac(chain), q(chain.getNrOfJoints()), J(chain.getNrOfJoints()) {}
  KDL::Chain chain;
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jac;
  KDL::JntArray q;
  KDL::Jacobian J;
  KDL::Frame frame;
};

Kinematics::Kinematics(const Robot& robot, Backend backend)
    : robot_(robot),
      backend_(backend),
      solvers_(backend == Backend::kdl ? std::make_unique<Solvers>(robot_.chain()) : nullptr),
      position_(Eigen::Vector3d::Zero()),
      rotation_(Eigen::Matrix3d::Identity()),
      jacobian_(Jacobian::Zero(6, robot.dof())) {}

Kinematics::~Kinematics() = default;
Kinematics::Kinematics(Kinematics&&) noexcept = default;
Kinematics& Kinematics::operator=(Kinematics&&) noexcept = default;

void Kinematics::update(const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (backend_ == Backend::onepass) {
    robot_.flat_chain().evaluate(q.data(), position_, rotation_, jacobian_.data());
    return;
  }
  Solvers& s = *solvers_;
  s.q.data = q;
  s.fk.JntToCart(s.q, s.frame);
  s.jac.JntToJac(s.q, s.J);
  for (int i = 0; i < 3; ++i) {
    position_(i) = s.frame.p(i);
    for (int j = 0; j < 3; ++j) rotation_(i, j) = s.frame.M(i, j);
  }
  jacobian_ = s.J.data;
}

const Eigen::Vector3d& Kinematics::position() const { return position_; }
const Eigen::Matrix3d& Kinematics::rotation() const { return rotation_; }
const Jacobian& Kinematics::jacobian() const { return jacobian_; }

}  // namespace taylorik

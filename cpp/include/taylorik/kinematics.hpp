// Scratch space to evaluate a Robot's tip position and Jacobian in the loop.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "taylorik/robot.hpp"

namespace taylorik {

/// Evaluates a Robot's tip frame and Jacobian, allocating nothing per call.
///
/// With the kdl backend it holds a copy of the chain, KDL solvers and their
/// buffers, so it is not thread-safe: use one per thread (the planner makes
/// one per run).
class Kinematics {
 public:
  explicit Kinematics(const Robot& robot, Backend backend = Backend::onepass);
  ~Kinematics();
  Kinematics(Kinematics&&) noexcept;
  Kinematics& operator=(Kinematics&&) noexcept;

  /// Evaluate at q (size dof, rad or m); read the results with the accessors.
  void update(const Eigen::Ref<const Eigen::VectorXd>& q);
  /// Tip position in the base frame after the last update (m).
  const Eigen::Vector3d& position() const;
  /// Tip rotation matrix in the base frame after the last update.
  const Eigen::Matrix3d& rotation() const;
  /// 6×dof Jacobian after the last update (see taylorik::Jacobian).
  const Jacobian& jacobian() const;

 private:
  struct Solvers;
  Robot robot_;
  Backend backend_;
  std::unique_ptr<Solvers> solvers_;  // kdl backend only
  Eigen::Vector3d position_;
  Eigen::Matrix3d rotation_;
  Jacobian jacobian_;
};

}  // namespace taylorik

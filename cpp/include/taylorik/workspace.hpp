// Per-thread scratch for a Robot's kinematics (Pinocchio's Model/Data split:
// the Robot is the immutable model, a Workspace the data of one thread).
#pragma once

#include <Eigen/Core>
#include <memory>

#include "taylorik/robot.hpp"

namespace taylorik {

/// The tip pose and Jacobian of a Robot at the last q it was updated at.
/// Allocates at construction only. References the Robot (which must outlive
/// it); with the kdl backend it also holds KDL solvers on its own copy of the
/// chain (KDL joints cache poses in mutable members). Not thread-safe: one
/// per thread.
class Workspace {
 public:
  /// \param[in] robot   the arm (kept by reference)
  /// \param[in] backend one-pass (FlatChain) or KDL's solvers
  /// \throws InvalidArgument if the one-pass kinematics cannot take the chain
  explicit Workspace(const Robot& robot, Backend backend = Backend::onepass);
  ~Workspace();
  Workspace(Workspace&&) noexcept;
  Workspace& operator=(Workspace&&) = delete;
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

  /// Evaluate at q. With `rotation` false only the tip position and the
  /// linear Jacobian rows are computed (rotation() and angular() then hold
  /// stale values): position tasks need no more, and it is cheaper.
  /// \param[in] q        joint values (size dof, rad or m)
  /// \param[in] rotation also compute the tip rotation and the angular rows
  void update(const double* q, bool rotation = true);

  const Robot& robot() const { return *robot_; }
  Backend backend() const { return backend_; }
  /// Tip position in the base frame (m).
  const Eigen::Vector3d& position() const { return position_; }
  /// Tip rotation in the base frame (after a full update).
  const Eigen::Matrix3d& rotation() const { return rotation_; }
  /// 3×dof linear Jacobian rows (m per rad or per m), base frame, reference
  /// point at the tip.
  Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>, 0, Eigen::OuterStride<>> linear() const;
  /// 3×dof angular Jacobian rows (after a full update).
  Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>, 0, Eigen::OuterStride<>> angular() const;
  /// The full 6×dof Jacobian (after a full update), see taylorik::Jacobian.
  const Jacobian& jacobian() const { return jacobian_; }

 private:
  struct Solvers;
  const Robot* robot_;
  Backend backend_;
  const FlatChain* flat_;             // one-pass backend
  std::unique_ptr<Solvers> solvers_;  // kdl backend
  Eigen::Vector3d position_;
  Eigen::Matrix3d rotation_;
  Jacobian jacobian_;                                     // full update: 6×dof
  Eigen::Matrix<double, 3, Eigen::Dynamic> linear_only_;  // position-only update: 3×dof
  bool full_ = true;                                      // what the last update computed
};

}  // namespace taylorik

// A KDL chain compiled into a flat list for one-pass kinematics.
#pragma once

#include <Eigen/Core>
#include <kdl/chain.hpp>
#include <vector>

namespace taylorik {

/// The chain as T(q) = C_0 · Z_1(q_1) · C_1 · … · Z_n(q_n) · C_n, where the C_j
/// are constant transforms (fixed segments and joint origins folded in) and
/// Z_j turns about, or slides along, the local z axis. Any joint axis a is
/// brought onto z by a constant rotation folded into the neighbouring C's, so
/// the loop needs only the cheap z case.
///
/// Written by hand (rather than calling KDL's solvers) because KDL computes the
/// pose and the Jacobian in two passes, with a general axis rotation per
/// joint; here both come out of one pass with ~50 flops and one sincos per
/// joint. Immutable: evaluate() is const and uses no member scratch.
class FlatChain {
 public:
  /// Most movable joints a chain may have (the scratch of evaluate() lives on the stack).
  static constexpr int kMaxJoints = 64;

  explicit FlatChain(const KDL::Chain& chain);

  int dof() const { return static_cast<int>(joints_.size()); }

  /// Tip position p (m) and rotation R in the base frame, and the 6×dof
  /// Jacobian (column-major, rows vx vy vz wx wy wz, reference point at the
  /// tip), all in one pass. Allocates nothing.
  /// \param[in]  q joint values (size dof, rad or m)
  /// \param[out] p tip position
  /// \param[out] R tip rotation
  /// \param[out] J 6×dof column-major storage
  void evaluate(const double* q, Eigen::Vector3d& p, Eigen::Matrix3d& R, double* J) const;

  /// Tip position p (m) and the 3×dof linear rows of the Jacobian
  /// (column-major), for position tasks: evaluate() without the rotation.
  /// \param[in]  q  joint values (size dof, rad or m)
  /// \param[out] p  tip position
  /// \param[out] Jv 3×dof column-major storage
  void position_jacobian(const double* q, Eigen::Vector3d& p, double* Jv) const;

  /// The arm as points, for link models: the base origin, each joint's
  /// origin (a point on its axis) and the tip, 3×(dof+2) column-major (m),
  /// and each joint's axis, 3×dof (unit vectors), all in the base frame.
  /// \param[in]  q       joint values (size dof)
  /// \param[out] origins 3×(dof+2) storage
  /// \param[out] axes    3×dof storage
  void joint_frames(const double* q, double* origins, double* axes) const;
  /// Whether joint j is revolute (else prismatic).
  bool revolute(int j) const { return joints_[j].revolute; }

 private:
  template <bool Full>
  void pass(const double* q, Eigen::Vector3d& p, Eigen::Matrix3d* R, double* J) const;

  struct Joint {
    Eigen::Matrix3d R;  // constant rotation before the joint
    Eigen::Vector3d p;  // constant translation before the joint
    bool revolute;
    bool identity;  // R is exactly I: skip the product
  };
  std::vector<Joint> joints_;
  Eigen::Matrix3d tip_R_;
  Eigen::Vector3d tip_p_;
};

}  // namespace taylorik

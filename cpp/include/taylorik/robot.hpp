// A serial kinematic chain read from a URDF: the arm the planner drives.
#pragma once

#include <Eigen/Core>
#include <kdl/chain.hpp>
#include <memory>
#include <string>
#include <vector>

#include "taylorik/flat_chain.hpp"

namespace taylorik {

/// A 6×dof Jacobian: rows vx vy vz wx wy wz in the base frame, reference point
/// at the tip origin (KDL's convention).
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;

/// How kinematics are computed: `onepass` (FlatChain, the default and the
/// fast one) or `kdl` (KDL's own solvers, kept as the reference).
enum class Backend { onepass, kdl };

/// A serial chain from a base link to a tip link of a URDF model.
///
/// Immutable once built: copies share the same chain, and every method is const
/// and keeps no scratch state, so one Robot may be used from many threads.
class Robot {
 public:
  /// Read a URDF file and take the chain from `base` to `tip`.
  /// \param[in] path URDF file
  /// \param[in] base name of the chain's base link
  /// \param[in] tip  name of the chain's tip link (a descendant of base)
  /// \throws UrdfFileNotFound, UrdfError
  static Robot from_urdf_file(const std::string& path, const std::string& base, const std::string& tip);

  /// The same, from URDF XML held in a string.
  static Robot from_urdf_string(const std::string& xml, const std::string& base, const std::string& tip);

  /// Number of movable joints on the chain (the n of the paper).
  int dof() const;
  /// Movable joints' names, base to tip.
  const std::vector<std::string>& joint_names() const;
  /// Lower joint limits (rad or m); -infinity for continuous joints.
  const Eigen::VectorXd& lower() const;
  /// Upper joint limits (rad or m); +infinity for continuous joints.
  const Eigen::VectorXd& upper() const;
  /// Joint speed limits from the URDF's `<limit velocity=…>` (rad/s or m/s);
  /// +infinity where the URDF gives none.
  const Eigen::VectorXd& max_velocity() const;
  const std::string& base() const;
  const std::string& tip() const;
  /// The URDF file it was read from; empty when read from a string.
  const std::string& source() const;
  /// The KDL chain from base to tip (fixed joints included as segments).
  /// KDL joints cache their last pose in mutable members, so evaluate a copy
  /// of it (as Kinematics does), never this shared one, from several threads.
  const KDL::Chain& chain() const;
  /// The same chain compiled for one-pass kinematics.
  const FlatChain& flat_chain() const;

  /// Tip frame in the base frame, as a homogeneous 4×4 matrix (metres).
  /// \param[in] q joint configuration (size dof, rad or m)
  /// \param[in] backend how to compute it
  Eigen::Matrix4d pose(const Eigen::Ref<const Eigen::VectorXd>& q, Backend backend = Backend::onepass) const;

  /// Geometric Jacobian of the tip (6×dof), see taylorik::Jacobian.
  /// \param[in] q joint configuration (size dof, rad or m)
  /// \param[in] backend how to compute it
  Jacobian jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Backend backend = Backend::onepass) const;

  /// Origins of the base frame and of every segment's tip frame along the chain
  /// ((segments+1)×3, metres, base frame): the arm as a stick figure.
  /// \param[in] q joint configuration (size dof, rad or m)
  Eigen::Matrix<double, Eigen::Dynamic, 3> link_positions(const Eigen::Ref<const Eigen::VectorXd>& q) const;

  /// Throws InvalidArgument unless q has dof finite entries.
  /// \param[in] q    joint configuration to check
  /// \param[in] name parameter name used in the message
  void check_configuration(const Eigen::Ref<const Eigen::VectorXd>& q, const std::string& name = "q") const;

 private:
  struct Data;
  explicit Robot(std::shared_ptr<const Data> data);
  std::shared_ptr<const Data> data_;
};

}  // namespace taylorik

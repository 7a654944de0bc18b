// What the end effector must do: a task maps q_k and the desired motion at
// t_k to the error e_k, its Jacobian and the desired rate (paper Eq. 4 with
// e = f(q) − p generalised to any task).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "taylorik/workspace.hpp"

namespace taylorik {

/// The desired motion at one instant.
struct Reference {
  /// Desired tip position on the task's position rows (m); the first
  /// Task::position_rows() entries are used (a PositionTask's axes, in order).
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  /// Its time derivative ṗ (m/s), same rows.
  Eigen::Vector3d pdot = Eigen::Vector3d::Zero();
  /// Desired tool orientation R_d in the base frame (orientation tasks only).
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  /// Desired angular velocity ω_d in the base frame (rad/s), Ṙ_d = [ω_d]× R_d.
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
};

/// Most rows a task may have (a full pose).
constexpr int kMaxTaskRows = 6;

/// A task of m rows. evaluate() gives, at the workspace's q:
///   e  (m)    the error, zero when the task is met (position rows in m,
///             orientation rows in rad);
///   v  (m)    the desired rate −∂e/∂t, what ṗ is to a position task;
///   J  (m×n)  ∂e/∂q,
/// so that the scheme's ė = J q̇ − v = −μ e reads q̇ = J⁺(v − μ e) (Eq. 4).
class Task {
 public:
  virtual ~Task() = default;
  /// Number of rows m (1 … kMaxTaskRows).
  virtual int rows() const = 0;
  /// Number of position rows (the leading rows; Reference::p holds their targets).
  virtual int position_rows() const = 0;
  /// Base axes (0 = x, 1 = y, 2 = z) of the position rows, in row order.
  virtual std::vector<int> position_axes() const = 0;
  /// Whether the task needs the tip rotation and angular Jacobian rows.
  virtual bool needs_rotation() const = 0;
  /// Short description, e.g. "PositionTask('xyz')".
  virtual std::string name() const = 0;
  /// \param[in]  ws  kinematics at q_k (updated with needs_rotation())
  /// \param[in]  ref the desired motion at t_k
  /// \param[out] e   m entries
  /// \param[out] v   m entries
  /// \param[out] J   m×dof, column-major with leading dimension m
  virtual void evaluate(const Workspace& ws, const Reference& ref, double* e, double* v, double* J) const = 0;
};

}  // namespace taylorik

// The settings of a run, shared by plan() and Stepper.
#pragma once

#include <memory>
#include <vector>

#include "taylorik/formula.hpp"
#include "taylorik/objective.hpp"
#include "taylorik/robot.hpp"
#include "taylorik/task.hpp"

namespace taylorik {

/// How the first s−1 steps, before the formula has its s past values, are made.
/// `euler`: the paper's Eq. 9. Its O(σ²) local error, left where the path
/// starts with a non-zero acceleration, bounds the maximum error by O(σ²)
/// near t = 0 (the paper's cusped paths start with zero acceleration).
/// `rk4`: classical Runge-Kutta on Eq. 4 with Eq. 9's gain, O(σ⁵) per step;
/// it needs the next sample of the path (StepInput::next). The default: a
/// formula of order p > 2 started by Eq. 9 falls back to O(σ²) on any path
/// that does not start at a cusp.
enum class Startup { euler, rk4 };

struct PlanOptions {
  double sigma = 0.01;                  ///< sampling time σ (s), > 0
  double h = 0.1;                       ///< step length h (dimensionless), in formula.convergent_h()
  Formula formula = Formula::taylor();  ///< the discrete scheme
  /// What the tip must do (default: its position on x, y, z).
  std::shared_ptr<const Task> task = default_task();
  /// λ (m) ≥ 0. With λ > 0, J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹ (damped least squares) and the
  /// run carries on through singularities; with λ = 0 it stops at one.
  double damping = 0.0;
  /// Smallest singular value of the task Jacobian (m/rad) below which an
  /// undamped run stops with SingularityError.
  double singular_threshold = 1e-4;
  /// Refuse h outside formula.convergent_h() (set false to explore instability).
  bool check_h = true;
  /// A run stops with DivergenceError once ‖e_k‖ exceeds ‖e_0‖ + max_error_growth (m)
  /// or a joint moves more than max_joint_step (rad or m) in one step.
  double max_error_growth = 1.0;
  double max_joint_step = 3.141592653589793;
  /// Kinematics backend: one-pass (fast) or KDL's solvers (reference).
  Backend backend = Backend::onepass;
  /// Start-up of the first s−1 steps (see Startup).
  Startup startup = Startup::rk4;
  /// Eq. 3's null-space objectives; their velocities add up (empty: u = 0, Eq. 4).
  std::vector<std::shared_ptr<const Objective>> objectives;

  /// Throws InvalidArgument naming the first option out of range.
  /// \param[in] robot the arm the options are for (task rows ≤ dof)
  void validate(const Robot& robot) const;

  static std::shared_ptr<const Task> default_task();
};

}  // namespace taylorik

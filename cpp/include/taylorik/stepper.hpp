// One step of the scheme, the unit that plan() loops over and that an online
// controller calls once per tick (in the manner of Ruckig's update()).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "taylorik/options.hpp"
#include "taylorik/task.hpp"

namespace taylorik {

/// What a step (or evaluate()) ended in.
enum class Status {
  ok,        ///< q_{k+1} computed
  singular,  ///< undamped and the task Jacobian's smallest singular value fell below the threshold
  diverged,  ///< the error or the joint step exceeded its guard, or a value was not finite
  limits,    ///< a joint limit and the task could not both hold (JointLimits, infeasible = stop)
};

/// The desired motion a step reads.
struct StepInput {
  Reference now;   ///< at t_k
  Reference next;  ///< at t_{k+1}: read only by the rk4 start-up (Stepper::in_startup())
};

/// What a step writes. Sized by the Stepper (Stepper::make_output()).
struct StepOutput {
  Eigen::VectorXd q;  ///< q_{k+1} (rad or m)
  /// q̇_k, the scheme's joint velocity at q_k: J⁺(v_k − μ e_k) + (I − J⁺J) u_k with
  /// the paper's μ = h/(bσ), the velocity the step takes (q_{k+1} = Σ c_j q_{k−j} + bσ q̇_k;
  /// rad/s or m/s; with saturated joints, the saturated step's). In the start-up b = 1;
  /// an rk4 start-up step is not q_k + σ q̇_k (q̇_k is Eq. 4's velocity at q_k)
  Eigen::VectorXd qdot;
  /// e_k at q_k (the task's rows: position m, orientation rad)
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxTaskRows, 1> error;
  Eigen::Vector3d position;  ///< tip position f(q_k) in the base frame (m)
};

namespace detail {
class StepCore;
}

/// The recurrence q_{k+1} = Σ_j c_j q_{k−j} + J⁺(q_k)(b σ v_k − h e_k) one
/// step at a time (Eq. 8, started by Eq. 9 or rk4), with v_k, e_k and J from
/// the task. Owns the history of past q (a ring buffer), the singularity
/// watch and the divergence guards. Allocates nothing after construction.
/// After a step that did not end in Status::ok, step() throws until reset().
class Stepper {
 public:
  /// \param[in] robot   the arm (copied: a Robot is a shared handle)
  /// \param[in] q0      initial joint configuration (size dof, rad or m)
  /// \param[in] options σ, h, formula, task, damping, guards, backend, start-up
  /// \throws InvalidArgument on bad options or q0
  Stepper(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q0, const PlanOptions& options);
  ~Stepper();
  Stepper(Stepper&&) noexcept;
  Stepper& operator=(Stepper&&) noexcept;

  /// Advance one step from q_k: write q_{k+1}, e_k and f(q_k) into out.
  /// \param[in]  in  the desired motion at t_k (and t_{k+1} during an rk4 start-up)
  /// \param[out] out sized by make_output()
  /// \throws InvalidArgument after a failed step (reset first)
  Status step(const StepInput& in, StepOutput& out);
  /// The same in closed loop: the measured joints replace q_k first.
  /// \param[in] q_measured size dof, finite
  Status step(const StepInput& in, const Eigen::Ref<const Eigen::VectorXd>& q_measured, StepOutput& out);
  /// e_k and f(q_k) at the current q_k without stepping, and q_k in out.q
  /// (e.g. for the last sample of a run); the singularity watch sees q_k, but
  /// a singular q_k does not fail (no step is taken from it).
  Status evaluate(const Reference& ref, StepOutput& out);
  /// Start again from q0 (step count, history, watch and status cleared).
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q0);

  /// A StepOutput of the right sizes.
  StepOutput make_output() const;
  Status status() const;
  /// Why the last step failed ("" while ok).
  const std::string& message() const;
  /// Steps taken since construction or reset (k).
  Eigen::Index steps() const;
  /// True while the next step is a start-up step (k < s − 1).
  bool in_startup() const;
  /// The current joints q_k.
  Eigen::VectorXd q() const;
  /// e_k of the last step or evaluate() (task rows; zero before the first).
  Eigen::Map<const Eigen::VectorXd> error() const;
  /// Smallest singular value of the task Jacobian met so far (m/rad; exact,
  /// by an SVD at the step of the smallest watched eigenvalue), and its step.
  double min_singular_value() const;
  Eigen::Index min_singular_step() const;
  const PlanOptions& options() const;
  const Robot& robot() const;

 private:
  std::unique_ptr<detail::StepCore> core_;
};

}  // namespace taylorik

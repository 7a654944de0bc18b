// The state and the step behind Stepper, shared with plan(). Internal.
#pragma once

#include <limits>
#include <memory>
#include <string>

#include "taylorik/objectives/joint_limits.hpp"
#include "taylorik/stepper.hpp"
#include "taylorik/workspace.hpp"

namespace taylorik::detail {

/// Size-independent state; the step itself is a template over the task rows
/// and the joint count (stepper.cpp), reached through one virtual call.
class StepCore {
 public:
  StepCore(const Robot& robot, const PlanOptions& o);
  virtual ~StepCore() = default;
  /// One step from q_k, writing q_{k+1} (dof values), e_k (rows values) and,
  /// unless nullptr, q̇_k (dof values) straight into the caller's storage:
  /// plan() passes its result rows.
  /// \param[in] q_measured dof values replacing q_k, or nullptr
  virtual Status step(const StepInput& in, const double* q_measured, double* q_next, double* error,
                      double* qdot) = 0;
  /// e_k (and q̇_k unless nullptr) at q_k without stepping.
  virtual Status evaluate(const Reference& ref, double* error, double* qdot) = 0;
  virtual void reset(const Eigen::Ref<const Eigen::VectorXd>& q0) = 0;
  /// The current joints q_k.
  virtual Eigen::Map<const Eigen::VectorXd> q() const = 0;
  /// SVD at the q of the smallest watched eigenvalue (a kinematics evaluation).
  virtual double exact_min_singular_value() = 0;

  const Robot& robot() const { return robot_; }
  const PlanOptions& options() const { return o_; }
  Status status() const { return status_; }
  const std::string& message() const { return message_; }
  Eigen::Index steps() const { return k_; }
  Eigen::Index min_singular_step() const { return min_step_; }
  /// Whether the last step got as far as computing q_{k+1} (StepOutput::q).
  bool stepped() const { return stepped_; }
  /// The exact value that made a step singular.
  double singular_value() const { return singular_value_; }
  /// e_k of the last step or evaluate().
  Eigen::Map<const Eigen::VectorXd> error() const { return {e_data_, rows_}; }
  /// Tip position f(q_k) of the last step or evaluate() (m).
  const Eigen::Vector3d& position() const { return position_; }

 protected:
  const Robot robot_;  // a shared handle: the Workspace references this copy
  const PlanOptions o_;
  std::shared_ptr<const Task> task_;
  Workspace ws_;
  const double lambda2_, threshold2_;
  const objectives::JointLimits* limits_ = nullptr;  // the hard limits, if an objective asks for them
  Eigen::VectorXd q0_;                               // the run's start (objectives read it)
  Eigen::Index k_ = 0;
  int head_ = 0;
  Status status_ = Status::ok;
  std::string message_;
  double min_eigen_ = std::numeric_limits<double>::infinity();
  Eigen::Index min_step_ = 0;
  Eigen::VectorXd q_at_min_;
  double singular_value_ = 0.0;
  double error_limit2_ = -1.0;
  bool stepped_ = false;
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();  // f(q_k): the rk4 stages move ws_
  const double* e_data_ = nullptr;                      // the step's e_k (set by the sized core)
  Eigen::Index rows_ = 0;
};

/// The step for robot and options (validated here).
std::unique_ptr<StepCore> make_step_core(const Robot& robot, const PlanOptions& o);

}  // namespace taylorik::detail

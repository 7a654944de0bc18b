// The state and the step behind Stepper, shared with plan(). Internal.
#pragma once

#include <limits>
#include <memory>
#include <string>

#include "small_cholesky.hpp"
#include "taylorik/objectives/joint_limits.hpp"
#include "taylorik/plan.hpp"
#include "taylorik/stepper.hpp"
#include "taylorik/workspace.hpp"

namespace taylorik::detail {

/// A run's samples, row k at time kσ (plan()'s arrays): p and ṗ on the task's
/// position rows, and for pose tasks R_d (9 values, row-major) and ω_d, else nullptr.
struct SampleRows {
  const Eigen::Ref<const RowMatrix>& p;
  const Eigen::Ref<const RowMatrix>& pdot;
  const Eigen::Ref<const RowMatrix>* R;
  const Eigen::Ref<const RowMatrix>* omega;
};

/// Sample k into a Reference. Always inlined: GCC kept it out of the loop, a call a step.
TAYLORIK_INLINE void load(const SampleRows& s, Eigen::Index k, Reference& ref) {
  if (s.p.cols() == 3) {
    ref.p = Eigen::Map<const Eigen::Vector3d>(s.p.row(k).data());
    ref.pdot = Eigen::Map<const Eigen::Vector3d>(s.pdot.row(k).data());
  } else {
    ref.p.head(s.p.cols()) = s.p.row(k).transpose();
    ref.pdot.head(s.p.cols()) = s.pdot.row(k).transpose();
  }
  if (s.R) {
    ref.R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(s.R->row(k).data());
    ref.omega = s.omega->row(k).transpose();
  }
}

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
  /// plan()'s loop past the start-up: steps k = first … last−1 from the samples
  /// (sample k alone: no look-ahead, no given rows), writing q_{k+1} into row k+1
  /// of rows.q and e_k, q̇_k into row k of rows.error, rows.qdot. The same step as
  /// step(), inlined into the loop here: a virtual call and its frame a step cost
  /// a tenth of the step's own work outside the kinematics. Returns the k of the
  /// first step that was not ok (status() says why), else last.
  virtual Eigen::Index steps(const SampleRows& samples, Eigen::Index first, Eigen::Index last,
                             PlanRows& rows) = 0;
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
  const Eigen::Vector3d& position() const { return *position_; }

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
  double singular_value_ = 0.0;
  double error_limit2_ = -1.0;
  bool stepped_ = false;
  const Eigen::Vector3d* position_ = nullptr;  // f(q_k), in the sized core
  const double* e_data_ = nullptr;             // the step's e_k (set by the sized core)
  Eigen::Index rows_ = 0;
};

/// The step for robot and options (validated here).
std::unique_ptr<StepCore> make_step_core(const Robot& robot, const PlanOptions& o);

}  // namespace taylorik::detail

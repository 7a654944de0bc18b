// The one s-step recurrence that every discrete scheme of the library runs.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "taylorik/errors.hpp"
#include "taylorik/formula.hpp"
#include "taylorik/robot.hpp"

namespace taylorik {

/// Row-major so that row k (time kσ) is contiguous, like a C-ordered numpy array.
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// How the first s−1 steps, before the formula has its s past values, are made.
/// `euler`: the paper's Eq. 9. Its O(σ²) local error, left where the path
/// starts with a non-zero acceleration, bounds the maximum error by O(σ²)
/// near t = 0 (the paper's cusped paths start with zero acceleration).
/// `rk4`: classical Runge-Kutta on Eq. 4 with Eq. 9's gain, O(σ⁵) per step.
enum class Startup { euler, rk4 };

struct PlanOptions {
  double sigma = 0.01;                 ///< sampling time σ (s), > 0
  double h = 0.1;                      ///< step length h (dimensionless), in formula.convergent_h()
  Formula formula = Formula::taylor(); ///< the discrete scheme
  std::vector<int> axes{0, 1, 2};      ///< task rows: 0 = x, 1 = y, 2 = z of the tip in the base frame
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
  Startup startup = Startup::euler;
};

struct PlanResult {
  RowMatrix q;       ///< (N+1)×dof joint trajectory, row k at time kσ (rad or m)
  RowMatrix actual;  ///< (N+1)×m tip position f(q_k) on the task axes (m)
  RowMatrix error;   ///< (N+1)×m e_k = f(q_k) − p_k (m)
  /// Smallest singular value of the task Jacobian met (m/rad) and the step it was met at.
  double min_singular_value = std::numeric_limits<double>::infinity();
  Eigen::Index min_singular_step = 0;
};

/// The task Jacobian became (nearly) singular in an undamped run.
class SingularityError : public Error {
 public:
  SingularityError(const std::string& what, Eigen::Index step, double time, Eigen::VectorXd q,
                   double value, PlanResult partial)
      : Error(what), step(step), time(time), q(std::move(q)), value(value),
        partial(std::move(partial)) {}
  Eigen::Index step;   ///< k
  double time;         ///< kσ (s)
  Eigen::VectorXd q;   ///< q_k
  double value;        ///< smallest singular value at q_k (m/rad)
  PlanResult partial;  ///< rows 0 … step of the run (q_k and its error included)
};

/// The caller asked the run to stop (Interrupt returned true).
class Interrupted : public Error {
 public:
  Interrupted(const std::string& what, Eigen::Index step, PlanResult partial)
      : Error(what), step(step), partial(std::move(partial)) {}
  Eigen::Index step;    ///< the last step computed
  PlanResult partial;   ///< rows 0 … step of the run
};

/// Polled by plan() every kInterruptInterval steps; returning true stops the
/// run with Interrupted. The Python bindings check for Ctrl-C here.
using Interrupt = std::function<bool()>;
/// Steps between two polls: about 1.4 ms of a PUMA560 run (8 ms with KDL's
/// solvers), so a stop comes well within 0.1 s at a cost below 0.1%.
constexpr Eigen::Index kInterruptInterval = 4096;

/// The recurrence blew up (non-finite values, or an exploding error or joint step).
class DivergenceError : public Error {
 public:
  DivergenceError(const std::string& what, Eigen::Index step, PlanResult partial)
      : Error(what), step(step), partial(std::move(partial)) {}
  Eigen::Index step;    ///< first step k whose values are bad
  PlanResult partial;   ///< rows 0 … step of the run (the last one holds the bad values)
};

/// Bytes plan() allocates for its result: (N+1)·(dof + 2m) doubles.
/// \param[in] rows N+1 \param[in] dof joints \param[in] m task rows
double plan_result_bytes(Eigen::Index rows, int dof, int m);

/// Run the recurrence q_{k+1} = Σ_j c_j q_{k−j} + J⁺(q_k)(b σ ṗ_k − h e_k),
/// e_k = f(q_k) − p_k, with Euler (Eq. 9) for the first s−1 steps.
/// \param[in] robot    the arm
/// \param[in] desired  (N+1)×m desired tip positions p_k on the task axes (m)
/// \param[in] velocity (N+1)×m their time derivatives ṗ_k (m/s)
/// \param[in] q0       initial joint configuration (size dof, rad or m)
/// \param[in] options  σ, h, formula, axes, damping
/// \param[in] interrupt polled every kInterruptInterval steps (may be empty)
/// \throws InvalidArgument on bad input, SingularityError, DivergenceError, Interrupted
PlanResult plan(const Robot& robot, const Eigen::Ref<const RowMatrix>& desired,
                const Eigen::Ref<const RowMatrix>& velocity,
                const Eigen::Ref<const Eigen::VectorXd>& q0, const PlanOptions& options,
                const Interrupt& interrupt = {});

}  // namespace taylorik

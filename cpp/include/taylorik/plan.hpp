// A whole run: plan() loops Stepper's step over a sampled path.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "taylorik/errors.hpp"
#include "taylorik/formula.hpp"
#include "taylorik/options.hpp"
#include "taylorik/robot.hpp"
#include "taylorik/stepper.hpp"

namespace taylorik {

/// Row-major so that row k (time kσ) is contiguous, like a C-ordered numpy array.
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct PlanResult {
  RowMatrix q;  ///< (N+1)×dof joint trajectory, row k at time kσ (rad or m)
  /// (N+1)×p tip position on the task's position rows (m): desired + e_k's position
  /// rows (the run itself stores only e_k), f(q_k) exactly where f and p are within a
  /// factor 2, else within half an ulp of e_k plus half an ulp of f(q_k)
  RowMatrix actual;
  RowMatrix error;  ///< (N+1)×m task error e_k (position rows m, orientation rows rad)
  /// (N+1)×dof the scheme's joint velocity q̇_k = J⁺(v_k − μ e_k) + (I − J⁺J) u_k at q_k,
  /// μ = h/(bσ) (the paper's: the step is q_{k+1} = Σ c_j q_{k−j} + bσ q̇_k; in the start-up
  /// b = 1, and an rk4 step or a given start-up row is not q_k + σ q̇_k; rad/s or m/s; the
  /// last row at q_N, where no step is taken)
  RowMatrix qdot;
  /// Smallest singular value of the task Jacobian met (m/rad) and the step it was met at.
  double min_singular_value = std::numeric_limits<double>::infinity();
  Eigen::Index min_singular_step = 0;
};

/// The task Jacobian became (nearly) singular in an undamped run.
class SingularityError : public Error {
 public:
  SingularityError(const std::string& what, Eigen::Index step, double time, Eigen::VectorXd q, double value,
                   PlanResult partial)
      : Error(what), step(step), time(time), q(std::move(q)), value(value), partial(std::move(partial)) {}
  Eigen::Index step;   ///< k
  double time;         ///< kσ (s)
  Eigen::VectorXd q;   ///< q_k
  double value;        ///< smallest singular value at q_k (m/rad)
  PlanResult partial;  ///< rows 0 … step of the run (q_k and its error included)
};

/// The recurrence blew up (non-finite values, or an exploding error or joint step).
class DivergenceError : public Error {
 public:
  DivergenceError(const std::string& what, Eigen::Index step, PlanResult partial)
      : Error(what), step(step), partial(std::move(partial)) {}
  Eigen::Index step;   ///< first step k whose values are bad
  PlanResult partial;  ///< rows 0 … step of the run (the last one holds the bad values)
};

/// A joint limit and the task could not both hold (JointLimits, infeasible = stop).
class JointLimitError : public Error {
 public:
  JointLimitError(const std::string& what, Eigen::Index step, PlanResult partial)
      : Error(what), step(step), partial(std::move(partial)) {}
  Eigen::Index step;   ///< the step that could not keep both
  PlanResult partial;  ///< rows 0 … step of the run
};

/// The caller asked the run to stop (Interrupt returned true).
class Interrupted : public Error {
 public:
  Interrupted(const std::string& what, Eigen::Index step, PlanResult partial)
      : Error(what), step(step), partial(std::move(partial)) {}
  Eigen::Index step;   ///< the last step computed
  PlanResult partial;  ///< rows 0 … step of the run
};

/// Polled by plan() every kInterruptInterval steps; returning true stops the
/// run with Interrupted. The Python bindings check for Ctrl-C here.
using Interrupt = std::function<bool()>;
/// Steps between two polls: few enough that a stop comes promptly, with either
/// backend, and enough that polling costs nothing measurable (figures:
/// benchmarks/README.md).
constexpr Eigen::Index kInterruptInterval = 4096;

/// Bytes of a PlanResult: (N+1)·(2 dof + p + m) doubles (q, q̇, the tip, the error).
/// \param[in] rows N+1 \param[in] dof joints \param[in] p position rows \param[in] m task rows
double plan_result_bytes(Eigen::Index rows, int dof, int p, int m);

/// Run the recurrence q_{k+1} = Σ_j c_j q_{k−j} + J⁺(q_k)(b σ v_k − h e_k)
/// over a sampled path, one Stepper step per sample.
/// \param[in] robot    the arm
/// \param[in] desired  (N+1)×p desired tip positions p_k on the task's position rows (m)
/// \param[in] velocity (N+1)×p their time derivatives ṗ_k (m/s)
/// \param[in] q0       initial joint configuration (size dof, rad or m)
/// \param[in] options  σ, h, formula, task, damping, …
/// \param[in] interrupt polled every kInterruptInterval steps (may be empty)
/// \param[in] start_up  (s−1)×dof rows q_1 … q_{s−1} to use instead of the
///            start-up steps (e.g. from a finer run), or nullptr for options.startup
/// \throws InvalidArgument on bad input, SingularityError, DivergenceError, Interrupted
PlanResult plan(const Robot& robot, const Eigen::Ref<const RowMatrix>& desired,
                const Eigen::Ref<const RowMatrix>& velocity, const Eigen::Ref<const Eigen::VectorXd>& q0,
                const PlanOptions& options, const Interrupt& interrupt = {},
                const Eigen::Ref<const RowMatrix>* start_up = nullptr);

/// The same for a task with orientation rows (PoseTask).
/// \param[in] rotation (N+1)×9 desired tool orientations R_d,k, each row the
///            matrix in row-major order (rotations: orthonormal, det 1, to 1e-9)
/// \param[in] angular_velocity (N+1)×3 desired angular velocities ω_d,k (rad/s, base frame)
PlanResult plan(const Robot& robot, const Eigen::Ref<const RowMatrix>& desired,
                const Eigen::Ref<const RowMatrix>& velocity, const Eigen::Ref<const RowMatrix>& rotation,
                const Eigen::Ref<const RowMatrix>& angular_velocity,
                const Eigen::Ref<const Eigen::VectorXd>& q0, const PlanOptions& options,
                const Interrupt& interrupt = {}, const Eigen::Ref<const RowMatrix>* start_up = nullptr);

/// Where a run writes its rows, (N+1) each, row-major: q and q̇ dof columns, the error
/// m columns (the units of PlanResult's fields; the tip is desired + error).
struct PlanRows {
  Eigen::Map<RowMatrix> q, error, qdot;
};

/// Gives the storage for a run of `rows` samples once its inputs' shapes are checked
/// (a non-finite desired or velocity entry is found by the run, which then throws
/// InvalidArgument after writing rows).
using PlanAllocator = std::function<PlanRows(Eigen::Index rows, int dof, int p, int m)>;

/// What a run found besides its rows.
struct PlanWatch {
  double min_singular_value;       ///< smallest singular value of the task Jacobian met (m/rad)
  Eigen::Index min_singular_step;  ///< the step it was met at
};

/// plan() into storage the caller allocates (the Python bindings give memory they
/// reuse between runs). `rotation` and `angular_velocity` may be nullptr (position
/// tasks); the rest as plan(). Errors carry copies of the rows done (their `partial`).
PlanWatch plan_into(const Robot& robot, const Eigen::Ref<const RowMatrix>& desired,
                    const Eigen::Ref<const RowMatrix>& velocity, const Eigen::Ref<const RowMatrix>* rotation,
                    const Eigen::Ref<const RowMatrix>* angular_velocity,
                    const Eigen::Ref<const Eigen::VectorXd>& q0, const PlanOptions& options,
                    const Interrupt& interrupt, const Eigen::Ref<const RowMatrix>* start_up,
                    const PlanAllocator& allocate);

}  // namespace taylorik

#include "taylorik/plan.hpp"

#include <unistd.h>

#include <Eigen/LU>
#include <cmath>
#include <sstream>

#include "format.hpp"
#include "step_core.hpp"
#include "taylorik/workspace.hpp"

namespace taylorik {
namespace {

using detail::str;
using detail::vec_str;

// The tip f(q_k) on the position rows, as desired + error: e_k's position rows
// are f(q_k) − p_k, so this is f(q_k) exactly where f and p are within a factor
// 2 (f − p is then exact), else within half an ulp of e_k plus half an ulp of f.
// A run stores only e_k (a smaller result: 24 bytes a step less for x, y, z); a
// row whose error is not finite gets a non-finite tip too.
RowMatrix tip_rows(const Eigen::Ref<const RowMatrix>& P, const Eigen::Ref<const RowMatrix>& error) {
  return P.topRows(error.rows()) + error.leftCols(P.cols());
}

// Shapes, length and memory of the samples, and the rotations' and angular
// velocities' values (the options are checked by PlanOptions::validate when the
// step is made; desired's and velocity's finiteness by the run, check_rows).
void check_samples(const Robot& robot, const Eigen::Ref<const RowMatrix>& desired,
                   const Eigen::Ref<const RowMatrix>& velocity, const Eigen::Ref<const RowMatrix>* rotation,
                   const Eigen::Ref<const RowMatrix>* omega, const PlanOptions& o) {
  if (!o.task) throw InvalidArgument("task is empty: give a PositionTask or a PoseTask");
  const Eigen::Index p = o.task->position_rows(), rows = desired.rows();
  if (desired.cols() != p) {
    throw InvalidArgument("desired has " + std::to_string(desired.cols()) + " columns but task " +
                          o.task->name() + " has " + std::to_string(p) + " position rows: they must match");
  }
  if (velocity.rows() != rows || velocity.cols() != p) {
    throw InvalidArgument("velocity is " + std::to_string(velocity.rows()) + "x" +
                          std::to_string(velocity.cols()) + " but desired is " + std::to_string(rows) + "x" +
                          std::to_string(p) + ": they must have the same shape");
  }
  if (o.task->needs_rotation() && !rotation) {
    throw InvalidArgument("task " + o.task->name() +
                          " needs orientation samples (rotation and angular_velocity)");
  }
  if (rotation &&
      (rotation->rows() != rows || rotation->cols() != 9 || omega->rows() != rows || omega->cols() != 3)) {
    throw InvalidArgument("rotation must be " + std::to_string(rows) + "x9 and angular_velocity " +
                          std::to_string(rows) + "x3 (a row per sample), not " +
                          std::to_string(rotation->rows()) + "x" + std::to_string(rotation->cols()) +
                          " and " + std::to_string(omega->rows()) + "x" + std::to_string(omega->cols()));
  }
  const int s = o.formula.steps();
  if (rows < s + 1) {
    throw InvalidArgument("desired has " + std::to_string(rows) + " rows: formula '" + o.formula.name() +
                          "' needs at least " + std::to_string(s + 1) + " (its " + std::to_string(s - 1) +
                          " start-up steps and one step of its own); lengthen the duration or shorten sigma");
  }
  // desired and velocity: their finiteness is checked by the run (check_rows below)
  if (rotation) {
    for (Eigen::Index k = 0; k < rows; ++k) {
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(rotation->row(k).data());
      const double off = (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
      if (!R.allFinite() || !(off <= 1e-9) || !(std::abs(R.determinant() - 1.0) <= 1e-9)) {
        throw InvalidArgument("rotation row " + std::to_string(k) +
                              " is not a rotation matrix (orthonormal with determinant 1, to 1e-9): "
                              "|R Rᵀ − I| = " +
                              str(off) + ", det = " + str(R.determinant()));
      }
      if (!omega->row(k).allFinite()) {
        throw InvalidArgument("angular_velocity row " + std::to_string(k) + " has a non-finite entry");
      }
    }
  }
  const double need = plan_result_bytes(rows, robot.dof(), int(p), o.task->rows());
  const double have = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (have > 0 && need > have) {
    throw InvalidArgument("the result of " + std::to_string(rows) + " rows would need " +
                          str(need / double(1 << 30)) + " GiB, more than this machine's " +
                          str(have / double(1 << 30)) + " GiB: raise sigma or shorten the duration");
  }
}

// A non-finite p_k or ṗ_k makes e_k or q_{k+1} non-finite, which stops the run
// at step k (its guards): the samples are checked there, on rows 0 … last, and
// not in a pass of their own before the run (a sixth of the step's work beside
// the kinematics). The last sample's ṗ_N, read only for q̇_N, is checked apart.
// Only a failed run comes here: a plain scan.
void check_rows(const Eigen::Ref<const RowMatrix>& desired, const Eigen::Ref<const RowMatrix>& velocity,
                Eigen::Index last) {
  const std::pair<const char*, const Eigen::Ref<const RowMatrix>*> arrays[] = {{"desired", &desired},
                                                                               {"velocity", &velocity}};
  for (const auto& [name, a] : arrays) {
    for (Eigen::Index r = 0; r <= last; ++r) {
      if (!a->row(r).allFinite()) {
        throw InvalidArgument(std::string(name) + " row " + std::to_string(r) + " has a non-finite entry");
      }
    }
  }
}

// Given start-up rows: q_1 … q_{s−1}, each a valid configuration.
void check_start_up(const Robot& robot, const Eigen::Ref<const RowMatrix>& start_up, const PlanOptions& o) {
  const int s = o.formula.steps();
  if (start_up.rows() != s - 1 || start_up.cols() != robot.dof()) {
    throw InvalidArgument("start_up is " + std::to_string(start_up.rows()) + "x" +
                          std::to_string(start_up.cols()) + "; formula '" + o.formula.name() + "' needs " +
                          std::to_string(s - 1) + "x" + std::to_string(robot.dof()) +
                          " (q_1 … q_{s−1}, a row per start-up step)");
  }
  for (Eigen::Index k = 0; k < start_up.rows(); ++k) {
    robot.check_configuration(start_up.row(k).transpose(), "start_up row " + std::to_string(k));
  }
}

PlanWatch run(const Robot& robot, const Eigen::Ref<const RowMatrix>& P, const Eigen::Ref<const RowMatrix>& V,
              const Eigen::Ref<const RowMatrix>* rotation, const Eigen::Ref<const RowMatrix>* omega,
              const Eigen::Ref<const Eigen::VectorXd>& q0, const PlanOptions& options,
              const Interrupt& interrupt, const Eigen::Ref<const RowMatrix>* start_up,
              const PlanAllocator& allocate) {
  robot.check_configuration(q0, "q0");
  check_samples(robot, P, V, rotation, omega, options);
  PlanOptions o = options;
  if (start_up) {
    check_start_up(robot, *start_up, o);
    o.startup = Startup::euler;  // its steps are replaced: no need for the next sample
  }
  const std::unique_ptr<detail::StepCore> core = detail::make_step_core(robot, o);
  core->reset(q0);
  const Eigen::Index N = P.rows() - 1;
  const int p = o.task->position_rows(), m = o.task->rows(), s = o.formula.steps();
  PlanRows r = allocate(N + 1, robot.dof(), p, m);
  r.q.row(0) = q0.transpose();

  const detail::SampleRows samples{P, V, rotation, omega};
  auto load = [&](Eigen::Index k, Reference& ref) { detail::load(samples, k, ref); };
  // Rows 0 … k of the run so far, with the exact smallest singular value.
  auto head = [&](Eigen::Index k) {
    PlanResult partial;
    partial.q = r.q.topRows(k + 1);
    partial.error = r.error.topRows(k + 1);
    partial.actual = tip_rows(P, partial.error);
    partial.qdot = r.qdot.topRows(k + 1);  // a failed row's is NaN
    partial.min_singular_value = core->exact_min_singular_value();
    partial.min_singular_step = core->min_singular_step();
    return partial;
  };
  // A step that diverged on q_{k+1} (already in row k): its error too, if finite.
  auto bad_row = [&](Eigen::Index k) {
    const Eigen::VectorXd qk = r.q.row(k).transpose();
    if (qk.allFinite()) {
      Workspace ws(robot, o.backend);
      ws.update(qk.data(), o.task->needs_rotation());
      Reference ref;
      load(k, ref);
      Eigen::Matrix<double, kMaxTaskRows, 1> e, v;
      Eigen::MatrixXd J(m, robot.dof());
      o.task->evaluate(ws, ref, e.data(), v.data(), J.data());
      r.error.row(k) = e.head(m).transpose();
    } else {
      r.error.row(k).setConstant(std::numeric_limits<double>::quiet_NaN());
    }
  };
  auto failed = [&](Eigen::Index k) {
    check_rows(P, V, std::min(k + 1, N));  // a non-finite sample is bad input, not a divergence
    // the row whose values are bad gets no joint velocity
    r.qdot.row(core->stepped() ? k + 1 : k).setConstant(std::numeric_limits<double>::quiet_NaN());
    if (core->status() == Status::limits) throw JointLimitError(core->message(), k, head(k));
    if (core->status() == Status::singular) {
      throw SingularityError(core->message(), k, double(k) * o.sigma, r.q.row(k).transpose(),
                             core->singular_value(), head(k));
    }
    if (core->stepped()) {  // the bad values are q_{k+1}'s
      bad_row(k + 1);
      throw DivergenceError(core->message(), k + 1, head(k + 1));
    }
    throw DivergenceError(core->message(), k, head(k));
  };

  // The start-up one step at a time (the rk4 start-up reads the next sample;
  // given rows replace q_1 … q_{s−1} as the stepper's closed loop does, by
  // q_measured), then the rest in blocks that end where Ctrl-C is polled.
  StepInput in;
  const bool rk4 = o.startup == Startup::rk4;
  const Eigen::Index first = std::min<Eigen::Index>(N, s);
  load(0, in.now);
  for (Eigen::Index k = 0; k < first; ++k) {
    const bool lookahead = rk4 && k < s - 1;
    if (lookahead) load(k + 1, in.next);
    const double* given = nullptr;
    if (start_up && k >= 1) {
      r.q.row(k) = start_up->row(k - 1);
      given = r.q.row(k).data();
    }
    const Status status =
        core->step(in, given, r.q.row(k + 1).data(), r.error.row(k).data(), r.qdot.row(k).data());
    if (status != Status::ok) failed(k);
    if (lookahead) {
      std::swap(in.now, in.next);
    } else {
      load(k + 1, in.now);
    }
  }
  for (Eigen::Index k = first; k < N;) {
    // the block's last step a multiple of kInterruptInterval, where the poll comes
    const Eigen::Index end = std::min(N, (k / kInterruptInterval + 1) * kInterruptInterval + 1);
    k = core->steps(samples, k, end, r);
    if (k < end) failed(k);
    if (interrupt && (k - 1) % kInterruptInterval == 0 && interrupt()) {
      throw Interrupted("the run was interrupted at step " + std::to_string(k - 1) +
                            " (t = " + str(double(k - 1) * o.sigma) + " s)",
                        k - 1, head(k - 1));
    }
  }
  load(N, in.now);
  // The last sample: its error and the watch, no step from it.
  if (!V.row(N).allFinite()) {
    throw InvalidArgument("velocity row " + std::to_string(N) + " has a non-finite entry");
  }
  const Status last = core->evaluate(in.now, r.error.row(N).data(), r.qdot.row(N).data());
  if (last != Status::ok) {
    check_rows(P, V, N);
    throw DivergenceError(core->message(), N, head(N));
  }
  return {core->exact_min_singular_value(), core->min_singular_step()};
}

// plan()'s own storage: the PlanResult's matrices.
PlanResult run_owned(const Robot& robot, const Eigen::Ref<const RowMatrix>& P,
                     const Eigen::Ref<const RowMatrix>& V, const Eigen::Ref<const RowMatrix>* rotation,
                     const Eigen::Ref<const RowMatrix>* omega, const Eigen::Ref<const Eigen::VectorXd>& q0,
                     const PlanOptions& options, const Interrupt& interrupt,
                     const Eigen::Ref<const RowMatrix>* start_up) {
  PlanResult r;
  const PlanWatch w =
      run(robot, P, V, rotation, omega, q0, options, interrupt, start_up,
          [&r](Eigen::Index rows, int dof, int, int m) {
            r.q.resize(rows, dof);
            r.error.resize(rows, m);
            r.qdot.resize(rows, dof);
            return PlanRows{{r.q.data(), rows, dof}, {r.error.data(), rows, m}, {r.qdot.data(), rows, dof}};
          });
  r.actual = tip_rows(P, r.error);
  r.min_singular_value = w.min_singular_value;
  r.min_singular_step = w.min_singular_step;
  return r;
}

}  // namespace

double plan_result_bytes(Eigen::Index rows, int dof, int p, int m) {
  return double(rows) * double(2 * dof + p + m) * double(sizeof(double));
}

PlanResult plan(const Robot& robot, const Eigen::Ref<const RowMatrix>& desired,
                const Eigen::Ref<const RowMatrix>& velocity, const Eigen::Ref<const Eigen::VectorXd>& q0,
                const PlanOptions& options, const Interrupt& interrupt,
                const Eigen::Ref<const RowMatrix>* start_up) {
  return run_owned(robot, desired, velocity, nullptr, nullptr, q0, options, interrupt, start_up);
}

PlanResult plan(const Robot& robot, const Eigen::Ref<const RowMatrix>& desired,
                const Eigen::Ref<const RowMatrix>& velocity, const Eigen::Ref<const RowMatrix>& rotation,
                const Eigen::Ref<const RowMatrix>& angular_velocity,
                const Eigen::Ref<const Eigen::VectorXd>& q0, const PlanOptions& options,
                const Interrupt& interrupt, const Eigen::Ref<const RowMatrix>* start_up) {
  return run_owned(robot, desired, velocity, &rotation, &angular_velocity, q0, options, interrupt, start_up);
}

PlanWatch plan_into(const Robot& robot, const Eigen::Ref<const RowMatrix>& desired,
                    const Eigen::Ref<const RowMatrix>& velocity, const Eigen::Ref<const RowMatrix>* rotation,
                    const Eigen::Ref<const RowMatrix>* angular_velocity,
                    const Eigen::Ref<const Eigen::VectorXd>& q0, const PlanOptions& options,
                    const Interrupt& interrupt, const Eigen::Ref<const RowMatrix>* start_up,
                    const PlanAllocator& allocate) {
  if ((rotation == nullptr) != (angular_velocity == nullptr)) {
    throw InvalidArgument("give both rotation and angular_velocity, or neither");
  }
  return run(robot, desired, velocity, rotation, angular_velocity, q0, options, interrupt, start_up,
             allocate);
}

}  // namespace taylorik

#include "taylorik/planner.hpp"

#include <unistd.h>

#include <Eigen/SVD>
#include <cmath>
#include <optional>
#include <sstream>

#include "min_eigenvalue.hpp"
#include "small_cholesky.hpp"
#include "taylorik/kinematics.hpp"

namespace taylorik {
namespace {

std::string str(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

std::string vec_str(const Eigen::VectorXd& v) {
  std::ostringstream os;
  os.precision(6);
  os << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v(i);
  os << "]";
  return os.str();
}

void check_inputs(const Robot& robot, const Eigen::Ref<const RowMatrix>& desired,
                  const Eigen::Ref<const RowMatrix>& velocity,
                  const Eigen::Ref<const Eigen::VectorXd>& q0, const PlanOptions& o) {
  if (!(o.sigma > 0.0) || !std::isfinite(o.sigma)) {
    throw InvalidArgument("sigma = " + str(o.sigma) + " s: the sampling time must be finite and > 0");
  }
  const auto [h_lo, h_hi] = o.formula.convergent_h();
  if (!std::isfinite(o.h) || (o.check_h && !(o.h > h_lo && o.h < h_hi))) {
    throw InvalidArgument("h = " + str(o.h) + ": formula '" + o.formula.name() +
                          "' converges only for " + str(h_lo) + " < h < " + str(h_hi) +
                          (std::isfinite(o.h) ? " (pass check_h = false to run it anyway)" : ""));
  }
  if (!(o.damping >= 0.0) || !std::isfinite(o.damping)) {
    throw InvalidArgument("damping = " + str(o.damping) + " m: must be finite and >= 0");
  }
  if (!(o.singular_threshold >= 0.0) || !std::isfinite(o.singular_threshold)) {
    throw InvalidArgument("singular_threshold = " + str(o.singular_threshold) +
                          ": must be finite and >= 0");
  }
  if (!(o.max_error_growth > 0.0) || !(o.max_joint_step > 0.0)) {
    throw InvalidArgument("max_error_growth and max_joint_step must be > 0");
  }
  if (o.axes.empty() || o.axes.size() > 3) {
    throw InvalidArgument("axes has " + std::to_string(o.axes.size()) +
                          " entries: give 1 to 3 distinct axes out of x, y, z (0, 1, 2)");
  }
  for (std::size_t i = 0; i < o.axes.size(); ++i) {
    if (o.axes[i] < 0 || o.axes[i] > 2) {
      throw InvalidArgument("axes[" + std::to_string(i) + "] = " + std::to_string(o.axes[i]) +
                            ": accepted are 0 (x), 1 (y), 2 (z)");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (o.axes[i] == o.axes[j]) throw InvalidArgument("axes repeats axis " + std::to_string(o.axes[i]));
    }
  }
  const auto m = static_cast<Eigen::Index>(o.axes.size());
  if (desired.cols() != m) {
    throw InvalidArgument("desired has " + std::to_string(desired.cols()) + " columns but axes has " +
                          std::to_string(m) + " entries: they must match");
  }
  if (velocity.rows() != desired.rows() || velocity.cols() != desired.cols()) {
    throw InvalidArgument("velocity is " + std::to_string(velocity.rows()) + "x" +
                          std::to_string(velocity.cols()) + " but desired is " +
                          std::to_string(desired.rows()) + "x" + std::to_string(desired.cols()) +
                          ": they must have the same shape");
  }
  const int s = o.formula.steps();
  if (desired.rows() < s + 1) {
    throw InvalidArgument("desired has " + std::to_string(desired.rows()) + " rows: formula '" +
                          o.formula.name() + "' needs at least " + std::to_string(s + 1) +
                          " (its " + std::to_string(s - 1) +
                          " Euler start-up steps and one step of its own); lengthen the duration or shorten sigma");
  }
  for (const auto* a : {&desired, &velocity}) {
    if (!a->allFinite()) {
      Eigen::Index r = 0;
      while (a->row(r).allFinite()) ++r;
      throw InvalidArgument(std::string(a == &desired ? "desired" : "velocity") + " row " +
                            std::to_string(r) + " has a non-finite entry");
    }
  }
  robot.check_configuration(q0, "q0");
  const double need = plan_result_bytes(desired.rows(), robot.dof(), static_cast<int>(m));
  const double have = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (have > 0 && need > have) {
    throw InvalidArgument("the result of " + std::to_string(desired.rows()) + " rows would need " +
                          str(need / double(1 << 30)) + " GiB, more than this machine's " +
                          str(have / double(1 << 30)) + " GiB: raise sigma or shorten the duration");
  }
}

// The recurrence for a task of M rows and N joints (Eigen::Dynamic for any);
// fixed sizes keep J, J Jᵀ and its Cholesky factor on the stack and the loops unrolled.
template <int M, int N>
void run(const Robot& robot, const Eigen::Ref<const RowMatrix>& P,
         const Eigen::Ref<const RowMatrix>& Pdot, const PlanOptions& o, const Interrupt& interrupt,
         PlanResult& r) {
  using TaskJacobian = Eigen::Matrix<double, M, N>;
  using TaskMatrix = Eigen::Matrix<double, M, M>;
  using TaskVector = Eigen::Matrix<double, M, 1>;
  using JointVector = Eigen::Matrix<double, N, 1>;
  using JointMap = Eigen::Map<const JointVector>;
  const Eigen::Index steps = P.rows() - 1;
  const int n = robot.dof();
  const int s = o.formula.steps();
  const std::vector<double>& c = o.formula.c();
  const double lambda2 = o.damping * o.damping;
  const double threshold2 = o.singular_threshold * o.singular_threshold;

  // One-pass kinematics are called directly into fixed-size buffers; the KDL
  // backend goes through its solver workspace.
  const FlatChain* flat = o.backend == Backend::onepass ? &robot.flat_chain() : nullptr;
  std::optional<Kinematics> kdl;
  if (!flat) kdl.emplace(robot, Backend::kdl);
  Eigen::Matrix<double, 3, N> linear(3, n);  // the position rows of the Jacobian
  Eigen::Vector3d tip;
  TaskJacobian J(M, n);
  TaskMatrix A;
  SmallCholesky<M> chol;  // J Jᵀ is symmetric positive definite away from singularities
  MinEigenvalue<M> watch;
  TaskVector e, rhs;
  JointVector qnext(n);
  double error_limit2 = 0.0;
  double min_eigen = std::numeric_limits<double>::infinity();

  // The tip on the task axes and the task Jacobian at q.
  TaskVector f;
  auto task_kinematics = [&](const double* q, TaskVector& fq, TaskJacobian& Jq) {
    if (flat) {
      flat->position_jacobian(q, tip, linear.data());
    } else {
      kdl->update(JointMap(q, n));
      tip = kdl->position();
      linear = kdl->jacobian().topRows<3>();
    }
    for (int i = 0; i < M; ++i) {
      fq(i) = tip(o.axes[i]);
      Jq.row(i) = linear.row(o.axes[i]);
    }
  };
  // rk4 start-up: Eq. 4, q̇ = J⁺(q)(ṗ − μ(f(q) − p)) with Eq. 9's gain μ = h/σ,
  // by the classical Runge-Kutta method; between samples k and k+1 the path is
  // the cubic Hermite interpolant of (p, ṗ), whose midpoint value and slope are
  // exact to O(σ⁴) and O(σ³), so each start-up step errs by O(σ⁵).
  TaskJacobian Js(M, n);
  TaskVector fs;
  SmallCholesky<M> chol_s;
  auto rate = [&](const JointVector& q, const TaskVector& p, const TaskVector& pdot) -> JointVector {
    task_kinematics(q.data(), fs, Js);
    TaskMatrix As = Js * Js.transpose();
    As.diagonal().array() += lambda2;
    chol_s.compute(As);
    return Js.transpose() * chol_s.solve(pdot - (o.h / o.sigma) * (fs - p));
  };
  auto rk4_step = [&](Eigen::Index k, const JointVector& q) -> JointVector {
    const TaskVector p0 = P.row(k).transpose(), p1 = P.row(k + 1).transpose();
    const TaskVector v0 = Pdot.row(k).transpose(), v1 = Pdot.row(k + 1).transpose();
    const double dt = o.sigma;
    const TaskVector pm = 0.5 * (p0 + p1) + dt / 8 * (v0 - v1);
    const TaskVector vm = 1.5 / dt * (p1 - p0) - 0.25 * (v0 + v1);
    const JointVector k1 = rate(q, p0, v0);
    const JointVector k2 = rate(q + dt / 2 * k1, pm, vm);
    const JointVector k3 = rate(q + dt / 2 * k2, pm, vm);
    const JointVector k4 = rate(q + dt * k3, p1, v1);
    return q + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  };

  // The exact smallest singular value of a task Jacobian, by SVD: the
  // eigenvalue of J Jᵀ used in the loop carries an absolute error of about
  // ε·σ_max², which is noise for σ_min below √ε·σ_max.
  auto exact_singular_value = [&](const TaskJacobian& Jq) {
    if (n < M) return 0.0;
    // Dynamic-size: called rarely, and one SVD instantiation instead of
    // twelve fixed-size ones keeps the compile time sane.
    const Eigen::MatrixXd Jd = Jq;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jd);
    return svd.singularValues().minCoeff();
  };
  // The result's smallest singular value: exact, at the step of the smallest λ_min.
  auto refine_min_singular_value = [&]() {
    if (std::isfinite(min_eigen)) {
      task_kinematics(r.q.row(r.min_singular_step).data(), fs, Js);
      r.min_singular_value = exact_singular_value(Js);
    }
  };

  // Rows 0 … k of the run so far.
  auto head = [&](Eigen::Index k) {
    PlanResult partial;
    partial.q = r.q.topRows(k + 1);
    partial.actual = r.actual.topRows(k + 1);
    partial.error = r.error.topRows(k + 1);
    partial.min_singular_value = r.min_singular_value;
    partial.min_singular_step = r.min_singular_step;
    return partial;
  };
  // Stop at step k, keeping rows 0 … k; row k's tip and error are computed
  // here when the step failed before they were (from q_k if it is finite).
  auto diverged = [&](Eigen::Index k, bool tip_done, const std::string& why) {
    if (!tip_done) {
      if (r.q.row(k).allFinite()) {
        task_kinematics(r.q.row(k).data(), f, Js);
        r.actual.row(k) = f.transpose();
        r.error.row(k) = r.actual.row(k) - P.row(k);
      } else {
        r.actual.row(k).setConstant(std::numeric_limits<double>::quiet_NaN());
        r.error.row(k).setConstant(std::numeric_limits<double>::quiet_NaN());
      }
    }
    refine_min_singular_value();
    throw DivergenceError("the run diverged at step " + std::to_string(k) + " (t = " +
                              str(double(k) * o.sigma) + " s): " + why,
                          k, head(k));
  };

  for (Eigen::Index k = 0;; ++k) {
    const JointMap qk(r.q.row(k).data(), n);
    task_kinematics(qk.data(), f, J);
    r.actual.row(k) = f.transpose();
    e = r.actual.row(k).transpose() - P.row(k).transpose();
    r.error.row(k) = e.transpose();
    if (k == 0) error_limit2 = std::pow(e.norm() + o.max_error_growth, 2);
    if (!e.allFinite()) diverged(k, true, "the error is not finite");
    if (e.squaredNorm() > error_limit2) {
      diverged(k, true, "the error norm " + str(e.norm()) + " m exceeds ||e_0|| + max_error_growth = " +
                      str(std::sqrt(error_limit2)) + " m");
    }
    if (interrupt && k % kInterruptInterval == 0 && k > 0 && interrupt()) {
      refine_min_singular_value();
      throw Interrupted("the run was interrupted at step " + std::to_string(k) + " (t = " +
                            str(double(k) * o.sigma) + " s)",
                        k, head(k));
    }

    A.noalias() = J * J.transpose();
    chol.compute(A);
    // λ_min is needed only where it could be a new minimum or fall below the
    // threshold; elsewhere a bound rules both out.
    if (!MinEigenvalue<M>::rules_out(A, chol, std::max(min_eigen, threshold2))) {
      const double lmin = watch.value(A, chol, k);
      if (lmin < min_eigen) {
        min_eigen = lmin;
        r.min_singular_step = k;
      }
      // Near the threshold the decision is taken on the exact value ("near":
      // within twice the threshold plus the eigenvalue's noise, ~1e-8·σ_max).
      const double near = 2 * o.singular_threshold + 1e-7 * std::sqrt(A.trace());
      const double smin = lambda2 == 0.0 && std::sqrt(std::max(0.0, lmin)) < near
                              ? exact_singular_value(J)
                              : std::numeric_limits<double>::infinity();
      // The last sample is watched too (its smallest singular value is part of
      // the result), but it ends the run rather than stopping it: no step is
      // taken from it.
      if (smin < o.singular_threshold && k < steps) {
        const Eigen::VectorXd q_at = qk;
        refine_min_singular_value();
        throw SingularityError(
            "the task Jacobian is singular at step " + std::to_string(k) + " (t = " +
                str(double(k) * o.sigma) + " s, q = " + vec_str(q_at) + "): smallest singular value " +
                str(smin) + " < singular_threshold = " + str(o.singular_threshold) +
                "; pass damping > 0 to carry on with damped least squares",
            k, double(k) * o.sigma, q_at, smin, head(k));
      }
    }
    if (k == steps) break;
    if (lambda2 > 0.0) {
      A.diagonal().array() += lambda2;
      chol.compute(A);
    }

    // Eq. 9 for the first s−1 steps (or rk4), then Eq. 8 (or whichever formula).
    const bool startup = k < s - 1;
    if (startup && o.startup == Startup::rk4) {
      qnext = rk4_step(k, qk);
    } else if (startup) {
      rhs = o.sigma * Pdot.row(k).transpose() - o.h * e;
      qnext.noalias() = J.transpose() * chol.solve(rhs);
      qnext += qk;
    } else {
      rhs = o.formula.b() * o.sigma * Pdot.row(k).transpose() - o.h * e;
      qnext.noalias() = J.transpose() * chol.solve(rhs);
      for (int j = 0; j < s; ++j) qnext += c[j] * JointMap(r.q.row(k - j).data(), n);
    }
    r.q.row(k + 1) = qnext.transpose();
    if (!qnext.allFinite()) diverged(k + 1, false, "q is not finite");
    const double step = (qnext - qk).cwiseAbs().maxCoeff();
    if (step > o.max_joint_step) {
      diverged(k + 1, false, "a joint moved " + str(step) + " in one step, more than max_joint_step = " +
                          str(o.max_joint_step));
    }
  }
  refine_min_singular_value();
}

template <int M>
void run_task(const Robot& robot, const Eigen::Ref<const RowMatrix>& P,
              const Eigen::Ref<const RowMatrix>& Pdot, const PlanOptions& o,
              const Interrupt& interrupt, PlanResult& r) {
#ifdef TAYLORIK_DYNAMIC_SIZES_ONLY
  // Sanitizer builds: GCC takes many minutes over each instrumented copy.
  run<M, Eigen::Dynamic>(robot, P, Pdot, o, interrupt, r);
#else
  switch (robot.dof()) {  // the common arm sizes get fixed-size code
    case 5: return run<M, 5>(robot, P, Pdot, o, interrupt, r);
    case 6: return run<M, 6>(robot, P, Pdot, o, interrupt, r);
    case 7: return run<M, 7>(robot, P, Pdot, o, interrupt, r);
    default: return run<M, Eigen::Dynamic>(robot, P, Pdot, o, interrupt, r);
  }
#endif
}

}  // namespace

double plan_result_bytes(Eigen::Index rows, int dof, int m) {
  return double(rows) * double(dof + 2 * m) * double(sizeof(double));
}

PlanResult plan(const Robot& robot, const Eigen::Ref<const RowMatrix>& desired,
                const Eigen::Ref<const RowMatrix>& velocity,
                const Eigen::Ref<const Eigen::VectorXd>& q0, const PlanOptions& options,
                const Interrupt& interrupt) {
  check_inputs(robot, desired, velocity, q0, options);
  const Eigen::Index rows = desired.rows();
  const auto m = static_cast<Eigen::Index>(options.axes.size());
  PlanResult r;
  r.q.resize(rows, robot.dof());
  r.actual.resize(rows, m);
  r.error.resize(rows, m);
  r.q.row(0) = q0.transpose();
  switch (m) {
    case 1: run_task<1>(robot, desired, velocity, options, interrupt, r); break;
    case 2: run_task<2>(robot, desired, velocity, options, interrupt, r); break;
    default: run_task<3>(robot, desired, velocity, options, interrupt, r); break;
  }
  return r;
}

}  // namespace taylorik

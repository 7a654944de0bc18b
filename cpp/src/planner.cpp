#include "taylorik/planner.hpp"

#include <unistd.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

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

// Smallest eigenvalue of the symmetric m×m matrix A = J Jᵀ (closed form for m ≤ 3).
template <int M>
double min_eigenvalue(const Eigen::Matrix<double, M, M>& A) {
  if constexpr (M == 1) {
    return A(0, 0);
  } else {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, M, M>> eig;
    eig.computeDirect(A, Eigen::EigenvaluesOnly);
    return eig.eigenvalues()(0);
  }
}

// The recurrence for a task of M rows; fixed M keeps J Jᵀ and its LDLT on the stack.
template <int M>
void run(const Robot& robot, const Eigen::Ref<const RowMatrix>& P,
         const Eigen::Ref<const RowMatrix>& Pdot, const PlanOptions& o, PlanResult& r) {
  using TaskJacobian = Eigen::Matrix<double, M, Eigen::Dynamic>;
  using TaskMatrix = Eigen::Matrix<double, M, M>;
  using TaskVector = Eigen::Matrix<double, M, 1>;
  const Eigen::Index N = P.rows() - 1;
  const int n = robot.dof();
  const int s = o.formula.steps();
  const std::vector<double>& c = o.formula.c();
  const double lambda2 = o.damping * o.damping;

  Kinematics kin(robot);
  TaskJacobian J(M, n);
  TaskMatrix A;
  Eigen::LDLT<TaskMatrix> ldlt;
  TaskVector e, rhs;
  Eigen::VectorXd qnext(n);
  double error_limit = 0.0;

  auto diverged = [&](Eigen::Index k, const std::string& why) {
    PlanResult partial;
    partial.q = r.q.topRows(k + 1);
    partial.actual = r.actual.topRows(k + 1);
    partial.error = r.error.topRows(k + 1);
    partial.min_singular_value = r.min_singular_value;
    partial.min_singular_step = r.min_singular_step;
    throw DivergenceError("the run diverged at step " + std::to_string(k) + " (t = " +
                              str(double(k) * o.sigma) + " s): " + why,
                          k, std::move(partial));
  };

  for (Eigen::Index k = 0;; ++k) {
    kin.update(r.q.row(k).transpose());
    for (int i = 0; i < M; ++i) {
      r.actual(k, i) = kin.position()(o.axes[i]);
      J.row(i) = kin.jacobian().row(o.axes[i]);
    }
    e = r.actual.row(k).transpose() - P.row(k).transpose();
    r.error.row(k) = e.transpose();
    if (k == 0) error_limit = e.norm() + o.max_error_growth;
    if (!e.allFinite()) diverged(k, "the error is not finite");
    if (e.norm() > error_limit) {
      diverged(k, "the error norm " + str(e.norm()) + " m exceeds ||e_0|| + max_error_growth = " +
                      str(error_limit) + " m");
    }
    if (k == N) break;

    A.noalias() = J * J.transpose();
    const double smin = std::sqrt(std::max(0.0, min_eigenvalue<M>(A)));
    if (smin < r.min_singular_value) {
      r.min_singular_value = smin;
      r.min_singular_step = k;
    }
    if (lambda2 == 0.0 && smin < o.singular_threshold) {
      const Eigen::VectorXd qk = r.q.row(k).transpose();
      throw SingularityError(
          "the task Jacobian is singular at step " + std::to_string(k) + " (t = " +
              str(double(k) * o.sigma) + " s, q = " + vec_str(qk) + "): smallest singular value " +
              str(smin) + " < singular_threshold = " + str(o.singular_threshold) +
              "; pass damping > 0 to carry on with damped least squares",
          k, double(k) * o.sigma, qk, smin);
    }
    A.diagonal().array() += lambda2;
    ldlt.compute(A);

    // Eq. 9 for the first s−1 steps, then Eq. 8 (or whichever formula).
    const bool startup = k < s - 1;
    rhs = (startup ? 1.0 : o.formula.b()) * o.sigma * Pdot.row(k).transpose() - o.h * e;
    qnext.noalias() = J.transpose() * ldlt.solve(rhs);
    if (startup) {
      qnext += r.q.row(k).transpose();
    } else {
      for (int j = 0; j < s; ++j) qnext += c[j] * r.q.row(k - j).transpose();
    }
    r.q.row(k + 1) = qnext.transpose();
    if (!qnext.allFinite()) diverged(k + 1, "q is not finite");
    const double step = (r.q.row(k + 1) - r.q.row(k)).cwiseAbs().maxCoeff();
    if (step > o.max_joint_step) {
      diverged(k + 1, "a joint moved " + str(step) + " in one step, more than max_joint_step = " +
                          str(o.max_joint_step));
    }
  }
}

}  // namespace

double plan_result_bytes(Eigen::Index rows, int dof, int m) {
  return double(rows) * double(dof + 2 * m) * double(sizeof(double));
}

PlanResult plan(const Robot& robot, const Eigen::Ref<const RowMatrix>& desired,
                const Eigen::Ref<const RowMatrix>& velocity,
                const Eigen::Ref<const Eigen::VectorXd>& q0, const PlanOptions& options) {
  check_inputs(robot, desired, velocity, q0, options);
  const Eigen::Index rows = desired.rows();
  const auto m = static_cast<Eigen::Index>(options.axes.size());
  PlanResult r;
  r.q.resize(rows, robot.dof());
  r.actual.resize(rows, m);
  r.error.resize(rows, m);
  r.q.row(0) = q0.transpose();
  switch (m) {
    case 1: run<1>(robot, desired, velocity, options, r); break;
    case 2: run<2>(robot, desired, velocity, options, r); break;
    default: run<3>(robot, desired, velocity, options, r); break;
  }
  return r;
}

}  // namespace taylorik

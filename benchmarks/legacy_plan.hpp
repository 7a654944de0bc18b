// The planning loop as it was before the stepper redesign (taylorik 0.1's
// planner.cpp, position tasks, one-pass kinematics, Eq. 9 start-up), kept
// only as a yardstick: `taylorik bench` times it beside today's plan() in
// one run, which is how "plan() keeps its speed" is measured. Not library code.
#pragma once

#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "min_eigenvalue.hpp"
#include "small_cholesky.hpp"
#include "taylorik/formula.hpp"
#include "taylorik/robot.hpp"

namespace taylorik::bench::legacy {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct LegacyOptions {
  double sigma = 0.01, h = 0.2;
  Formula formula = Formula::taylor();
  std::vector<int> axes{0, 1, 2};
  double damping = 0.0, singular_threshold = 1e-4, max_error_growth = 1.0, max_joint_step = 3.141592653589793;
  enum { euler, rk4 } startup = euler;
};

struct LegacyResult {
  RowMatrix q, actual, error;
  double min_singular_value = std::numeric_limits<double>::infinity();
  Eigen::Index min_singular_step = 0;
};

// fixed sizes keep J, J Jᵀ and its Cholesky factor on the stack and the loops unrolled.
template <int M, int N>
void run(const Robot& robot, const Eigen::Ref<const RowMatrix>& P, const Eigen::Ref<const RowMatrix>& Pdot,
         const LegacyOptions& o, LegacyResult& r) {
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

  const FlatChain* flat = &robot.flat_chain();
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
    flat->position_jacobian(q, tip, linear.data());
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

  auto diverged = [&](Eigen::Index, bool, const std::string& why) { throw std::runtime_error(why); };
  for (Eigen::Index k = 0;; ++k) {
    const JointMap qk(r.q.row(k).data(), n);
    task_kinematics(qk.data(), f, J);
    r.actual.row(k) = f.transpose();
    e = r.actual.row(k).transpose() - P.row(k).transpose();
    r.error.row(k) = e.transpose();
    if (k == 0) error_limit2 = std::pow(e.norm() + o.max_error_growth, 2);
    if (!e.allFinite()) diverged(k, true, "the error is not finite");
    if (e.squaredNorm() > error_limit2) {
      diverged(k, true,
               "the error norm " + std::to_string(e.norm()) + " m exceeds ||e_0|| + max_error_growth = " +
                   std::to_string(std::sqrt(error_limit2)) + " m");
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
        throw std::runtime_error("singular");
      }
    }
    if (k == steps) break;
    if (lambda2 > 0.0) {
      A.diagonal().array() += lambda2;
      chol.compute(A);
    }

    // Eq. 9 for the first s−1 steps (or rk4), then Eq. 8 (or whichever formula).
    const bool startup = k < s - 1;
    if (startup && o.startup == LegacyOptions::rk4) {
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
      diverged(k + 1, false,
               "a joint moved " + std::to_string(step) +
                   " in one step, more than max_joint_step = " + std::to_string(o.max_joint_step));
    }
  }
  refine_min_singular_value();
}

/// The old plan(): position task on o.axes, sizes dispatched as before.
inline LegacyResult legacy_plan(const Robot& robot, const Eigen::Ref<const RowMatrix>& P,
                                const Eigen::Ref<const RowMatrix>& Pdot, const Eigen::VectorXd& q0,
                                const LegacyOptions& o) {
  LegacyResult r;
  r.q.resize(P.rows(), robot.dof());
  r.actual.resize(P.rows(), P.cols());
  r.error.resize(P.rows(), P.cols());
  r.q.row(0) = q0.transpose();
  if (P.cols() != 3 || robot.dof() != 6)
    throw std::invalid_argument("the yardstick runs 3-axis tasks of 6-joint arms");
  run<3, 6>(robot, P, Pdot, o, r);
  return r;
}

}  // namespace taylorik::bench::legacy

#include "taylorik/stepper.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "format.hpp"
#include "min_eigenvalue.hpp"
#include "small_cholesky.hpp"
#include "so3.hpp"
#include "step_core.hpp"
#include "taylorik/errors.hpp"
#include "taylorik/tasks/position.hpp"
#include "taylorik/workspace.hpp"

namespace taylorik {
namespace detail {
namespace {

// The desired motion halfway between two samples, σ apart, for the rk4
// start-up: the cubic Hermite interpolant of (p, ṗ), whose midpoint value
// and slope are exact to O(σ⁴) and O(σ³), and the same on SO(3) in the
// coordinates δ(t) of R_d(t) = exp(δ(t)) R_d(t_k): δ(0) = 0, δ̇(0) = ω_k,
// δ(σ) = log(R_{k+1} R_kᵀ), δ̇(σ) = J_l⁻¹(δ(σ)) ω_{k+1}, ω = J_l(δ) δ̇.
Reference midpoint(const Reference& a, const Reference& b, double dt, bool rotation) {
  Reference m;
  m.p = 0.5 * (a.p + b.p) + dt / 8 * (a.pdot - b.pdot);
  m.pdot = 1.5 / dt * (b.p - a.p) - 0.25 * (a.pdot + b.pdot);
  if (rotation) {
    const Eigen::Vector3d d1 = so3::log(b.R * a.R.transpose());
    const Eigen::Vector3d w1 = so3::left_jacobian_inverse(d1) * b.omega;
    const Eigen::Vector3d dm = 0.5 * d1 + dt / 8 * (a.omega - w1);
    const Eigen::Vector3d wm = 1.5 / dt * d1 - 0.25 * (a.omega + w1);
    m.R = so3::exp(dm) * a.R;
    m.omega = so3::left_jacobian(dm) * wm;
  }
  return m;
}

// The step for a task of M rows and an arm of N joints (Eigen::Dynamic for
// any): fixed sizes keep J, J Jᵀ and its Cholesky factor on the stack and the
// loops unrolled.
template <int M, int N>
class Core final : public StepCore {
  using TaskJacobian = Eigen::Matrix<double, M, N>;
  using TaskMatrix = Eigen::Matrix<double, M, M>;
  using TaskVector = Eigen::Matrix<double, M, 1>;
  using JointVector = Eigen::Matrix<double, N, 1>;
  using JointMap = Eigen::Map<const JointVector>;

 public:
  Core(const Robot& robot, const PlanOptions& o)
      : StepCore(robot, o),
        n_(robot.dof()),
        s_(o.formula.steps()),
        J_(M, n_),
        Js_(M, n_),
        J_at_min_(M, n_),
        Jd_(M, n_),
        svd_(M, n_),
        history_(n_, s_),
        qnext_(n_),
        u_(n_),
        null_(n_),
        dtask_(n_),
        d_(n_),
        dN_(n_),
        lo_(n_),
        hi_(n_),
        free_(n_),
        base_(n_),
        Jw_(M, n_),
        linear_(3, n_),
        mu_(o.h / o.sigma),
        inv_sigma_(1.0 / o.sigma),
        inv_bsigma_(1.0 / (o.formula.b() * o.sigma)) {
    // The paper's task on the one-pass kinematics: the chain straight into
    // e, v and J, without the Workspace and the Task's virtual evaluate()
    // (the same values: e = f(q) − p and J's rows copied, nothing computed
    // differently), as taylorik 0.1's loop did.
    const auto* position = dynamic_cast<const PositionTask*>(task_.get());
    if (M <= 3 && position && o.backend == Backend::onepass) {
      flat_ = &robot_.flat_chain();
      for (int i = 0; i < task_->rows(); ++i) axes_[i] = position->axes()[i];
      xyz_ = M == 3 && axes_[0] == 0 && axes_[1] == 1 && axes_[2] == 2;
    }
    e_.setZero();
    e_data_ = e_.data();
    position_ = &tip_;
    rows_ = M;
  }

  Status step(const StepInput& in, const double* q_measured, double* q_next, double* error,
              double* qdot) override {
    return step_inline(in, q_measured, q_next, error, qdot);
  }

  Eigen::Index steps(const SampleRows& samples, Eigen::Index k, Eigen::Index last, PlanRows& rows) override {
    StepInput in;
    for (; k < last; ++k) {
      load(samples, k, in.now);
      const Status s = step_inline(in, nullptr, rows.q.row(k + 1).data(), rows.error.row(k).data(),
                                   rows.qdot.row(k).data());
      if (s != Status::ok) return k;
    }
    return last;
  }

  // The step, kinematics → e_k → J⁺ → Σ c_j q_{k−j} + J⁺(bσṗ_k − h e_k) (+ bσ(I − J⁺J)u_k);
  // step() and steps() are this, inlined.
  TAYLORIK_INLINE Status step_inline(const StepInput& in, const double* q_measured, double* q_next,
                                     double* error, double* qdot) {
    if (status_ != Status::ok) {
      throw InvalidArgument("step() after a failed step (" + message_ + "): call reset(q0) first");
    }
    stepped_ = false;
    saturated_ = false;
    if (q_measured) history_.col(head_) = JointMap(q_measured, n_);
    const JointMap qk(history_.col(head_).data(), n_);
    // kinematics → e_k, v_k, J
    task_rows(qk.data(), in.now, e_, v_, J_);
    Eigen::Map<TaskVector>(error, M) = e_;
    if (!guard_error()) return status_;
    // J⁺ through the Cholesky factor of J Jᵀ (+ λ² I), watching σ_min
    if (!factor_and_watch(qk, true)) return status_;
    // Eq. 3's null-space velocity u_k from the objectives (none: u = 0, Eq. 4)
    if (!objectives_velocity(qk.data(), double(k_) * o_.sigma)) return status_;
    // Eq. 9 (or rk4) for the first s−1 steps, then Eq. 8 (or the formula's own):
    // q_{k+1} = base + J⁺ r + bσ (I − J⁺J) u_k
    const std::vector<double>& c = o_.formula.c();
    const bool startup = k_ < s_ - 1;
    const double b = startup ? 1.0 : o_.formula.b();
    const TaskVector r = b * o_.sigma * v_ - o_.h * e_;
    // The scheme's own joint velocity at q_k is the one the step takes,
    // q_{k+1} = Σ c_j q_{k−j} + bσ q̇_k: Eq. 3 with the paper's μ = h/(bσ)
    // (h = 2μσ under Eq. 8), q̇_k = J⁺(v_k − μ e_k) + (I − J⁺J) u_k. It is
    // the step's increment over bσ: no second solve.
    const double per_bsigma = startup ? inv_sigma_ : inv_bsigma_;
    const bool rk4 = startup && o_.startup == Startup::rk4;
    if (rk4) {
      const Eigen::Vector3d tip = tip_;  // f(q_k), which the stages' kinematics overwrite
      qnext_ = rk4_step(qk, in.now, in.next);
      tip_ = tip;
      base_ = qk;
      d_ = qnext_ - qk;
      dtask_.noalias() = J_.transpose() * chol_.solve(r);  // Euler's, should the saturation re-solve
    } else if (!has_u_ && !limits_) {
      // Eq. 8 as it reads (Eq. 9 in the start-up), with nothing else to add
      transpose_times(chol_.solve(r), qnext_.data());
      if (qdot) {  // a loop: Eigen's assignment ran out of line, a call a step
        const int n = N == Eigen::Dynamic ? n_ : N;
        for (int i = 0; i < n; ++i) qdot[i] = qnext_[i] * per_bsigma;
      }
      if (startup) {
        qnext_ += qk;
      } else {
        add_past(c);
      }
    } else {
      if (startup) {
        base_ = qk;
      } else {
        base_ = c[0] * past(0);
        for (int j = 1; j < s_; ++j) base_ += c[j] * past(j);
      }
      dtask_.noalias() = J_.transpose() * chol_.solve(r);
      d_ = dtask_;
      if (has_u_) d_ += b * o_.sigma * null_;
      qnext_ = base_ + d_;
    }
    if (limits_ && !within_limits(qnext_) && !saturate(r, b * o_.sigma, qk)) return status_;
    if (limits_) qnext_ = base_ + d_;
    Eigen::Map<JointVector>(q_next, n_) = qnext_;
    // q̇_k (set above on the path without objectives): the step's increment
    // over bσ, or under rk4 Eq. 4's velocity at q_k (Eq. 9's gain h/σ), and
    // with saturated joints the velocity the saturated step takes.
    if (qdot && (has_u_ || limits_ || rk4)) {
      Eigen::Map<JointVector> qd(qdot, n_);
      if (rk4 && !saturated_) {
        qd = dtask_ * per_bsigma;
        if (has_u_) qd += null_;
      } else {
        qd = d_ * per_bsigma;
      }
    }
    stepped_ = true;
    if (!guard_step(qk)) return status_;
    head_ = head_ + 1 == s_ ? 0 : head_ + 1;
    history_.col(head_) = qnext_;
    ++k_;
    return status_;
  }

  Status evaluate(const Reference& ref, double* error, double* qdot) override {
    const JointMap qk(history_.col(head_).data(), n_);
    task_rows(qk.data(), ref, e_, v_, J_);
    Eigen::Map<TaskVector>(error, M) = e_;
    if (qdot) Eigen::Map<JointVector>(qdot, n_).setConstant(std::numeric_limits<double>::quiet_NaN());
    if (!guard_error()) return status_;
    factor_and_watch(qk, false);
    if (!objectives_velocity(qk.data(), double(k_) * o_.sigma)) return status_;
    if (qdot) {  // the velocity the next step would take (its μ = h/(bσ))
      Eigen::Map<JointVector> qd(qdot, n_);
      const double mu = o_.h * (k_ < s_ - 1 ? inv_sigma_ : inv_bsigma_);
      qd.noalias() = J_.transpose() * chol_.solve(v_ - mu * e_);
      if (has_u_) qd += null_;
    }
    return status_;
  }

  void reset(const Eigen::Ref<const Eigen::VectorXd>& q0) override {
    robot_.check_configuration(q0, "q0");
    for (const auto& obj : o_.objectives) obj->check(robot_, q0);
    q0_ = q0;
    head_ = 0;
    history_.col(0) = q0;
    k_ = 0;
    status_ = Status::ok;
    message_.clear();
    min_eigen_ = std::numeric_limits<double>::infinity();
    min_step_ = 0;
    J_at_min_.setZero();
    error_limit2_ = -1.0;
    watch_ = MinEigenvalue<M>();
    e_.setZero();
  }

  Eigen::Map<const Eigen::VectorXd> q() const override { return {history_.col(head_).data(), n_}; }

  double exact_min_singular_value() override {
    if (!std::isfinite(min_eigen_)) return std::numeric_limits<double>::infinity();
    return exact_singular_value(J_at_min_);  // the J the step used (it depends on R_d for pose tasks)
  }

 private:
  JointMap past(int j) const {
    const int i = head_ - j < 0 ? head_ - j + s_ : head_ - j;
    return JointMap(history_.col(i).data(), n_);
  }

  // Σ_j c_j q_{k−j} added to qnext_, each element in j order as Eigen's
  // qnext_ += c_j q_{k−j} would (the same bits), written out so that GCC
  // keeps it in the step: the Eigen form ran out of line, a call per term.
  // For a fixed joint count the sums are kept in a local array (registers):
  // in qnext_ itself GCC stored every element after every term.
  TAYLORIK_INLINE void add_past(const std::vector<double>& c) {
    if constexpr (N != Eigen::Dynamic) {
      double x[N];
      for (int i = 0; i < N; ++i) x[i] = qnext_[i];
      for (int j = 0; j < s_; ++j) {
        const double cj = c[j];
        const double* p = past(j).data();
        for (int i = 0; i < N; ++i) x[i] += cj * p[i];
      }
      for (int i = 0; i < N; ++i) qnext_[i] = x[i];
    } else {
      double* __restrict x = qnext_.data();  // no q_{k−j} is qnext_'s storage
      for (int j = 0; j < s_; ++j) {
        const double cj = c[j];
        const double* __restrict p = past(j).data();
        for (int i = 0; i < n_; ++i) x[i] += cj * p[i];
      }
    }
  }

  // x = J_ᵀ y. For up to 3 rows written out, each element summed in row order
  // as Eigen's coefficient-wise product sums it (the same bits), so that it
  // stays in the step: Eigen's assignment ran out of line, a call a step.
  // (Over more rows Eigen sums in pairs of packets: its order is kept.)
  TAYLORIK_INLINE void transpose_times(const TaskVector& y, double* __restrict x) const {
    if constexpr (M <= 3) {
      const int n = N == Eigen::Dynamic ? n_ : N;
      for (int i = 0; i < n; ++i) {
        double sum = J_(0, i) * y(0);
        for (int m = 1; m < M; ++m) sum += J_(m, i) * y(m);
        x[i] = sum;
      }
    } else {
      Eigen::Map<JointVector>(x, n_).noalias() = J_.transpose() * y;
    }
  }

  // e, v and J at q, and the tip f(q) in tip_ (the rk4 stages call this too).
  // Always inlined: GCC kept it out of the loop, a call a step.
  TAYLORIK_INLINE void task_rows(const double* q, const Reference& ref, TaskVector& e, TaskVector& v,
                                 TaskJacobian& J) {
    if constexpr (M <= 3) {
      if (xyz_) {
        flat_->position_jacobian(q, tip_, J.data());
        e = tip_.template head<M>() - ref.p.template head<M>();
        v = ref.pdot.template head<M>();
        return;
      }
      if (flat_) {
        flat_->position_jacobian(q, tip_, linear_.data());
        for (int i = 0; i < M; ++i) {
          e(i) = tip_(axes_[i]) - ref.p(i);
          v(i) = ref.pdot(i);
          J.row(i) = linear_.row(axes_[i]);
        }
        return;
      }
    }
    ws_.update(q, task_->needs_rotation());
    task_->evaluate(ws_, ref, e.data(), v.data(), J.data());
    tip_ = ws_.position();
  }

  bool fail(Status s, std::string why) {
    status_ = s;
    message_ = std::move(why);
    return false;
  }

  std::string at() const {
    return "step " + std::to_string(k_) + " (t = " + str(double(k_) * o_.sigma) + " s)";
  }

  // ‖e_k‖ ≤ ‖e_0‖ + max_error_growth, and finite.
  TAYLORIK_INLINE bool guard_error() {
    if (error_limit2_ < 0.0) error_limit2_ = std::pow(e_.norm() + o_.max_error_growth, 2);
    // A finite ‖e‖² within the limit means a finite e: one test on the usual path.
    const double e2 = e_.squaredNorm();
    if (e2 <= error_limit2_ && std::isfinite(e2)) return true;
    return guard_error_in_full();
  }

  bool guard_error_in_full() {
    if (!e_.allFinite())
      return fail(Status::diverged, "the run diverged at " + at() + ": the error is not finite");
    if (e_.squaredNorm() > error_limit2_) {
      return fail(Status::diverged,
                  "the run diverged at " + at() + ": the error norm " + str(e_.norm()) +
                      " exceeds ||e_0|| + max_error_growth = " + str(std::sqrt(error_limit2_)));
    }
    return true;  // (an infinite max_error_growth passes an overflowing ‖e‖²)
  }

  // q_{k+1} finite and within max_joint_step of q_k: one pass on the usual path
  // (written out: Eigen's allFinite() and the guard around it ran out of line,
  // two calls a step), the messages out of line.
  TAYLORIK_INLINE bool guard_step(const JointMap& qk) {
    const int n = N == Eigen::Dynamic ? n_ : N;
    double not_finite = 0.0, step = 0.0;  // x − x is 0 for a finite x, NaN for ±inf or NaN
    for (int i = 0; i < n; ++i) {
      not_finite += qnext_[i] - qnext_[i];
      step = std::max(step, std::abs(qnext_[i] - qk[i]));
    }
    if (not_finite == 0.0 && step <= o_.max_joint_step) return true;
    return guard_step_in_full(qk);
  }

  bool guard_step_in_full(const JointMap& qk) {
    if (!qnext_.allFinite())
      return fail(Status::diverged, "the run diverged at " + next_at() + ": q is not finite");
    const double step = (qnext_ - qk).cwiseAbs().maxCoeff();
    if (step > o_.max_joint_step) {
      return fail(Status::diverged, "the run diverged at " + next_at() + ": a joint moved " + str(step) +
                                        " in one step, more than max_joint_step = " + str(o_.max_joint_step));
    }
    return true;
  }

  std::string next_at() const {
    return "step " + std::to_string(k_ + 1) + " (t = " + str(double(k_ + 1) * o_.sigma) + " s)";
  }

  // Factor J Jᵀ (+ λ²I) into chol_ and watch its smallest eigenvalue. λ_min is
  // needed only where it could be a new minimum or fall below the threshold;
  // elsewhere a bound rules both out. With `may_stop`, an undamped step below
  // the threshold fails. Inline, in the step, but for the SVD and the messages.
  TAYLORIK_INLINE bool factor_and_watch(const JointMap& qk, bool may_stop) {
    A_.noalias() = J_ * J_.transpose();
    chol_.compute(A_);
    if (!MinEigenvalue<M>::rules_out(A_, chol_, std::max(min_eigen_, threshold2_)) && !watch(qk, may_stop)) {
      return false;
    }
    if (lambda2_ > 0.0) {
      A_.diagonal().array() += lambda2_;
      chol_.compute(A_);
    }
    return true;
  }

  // λ_min of A_ where the bound could not rule out a new minimum or the threshold
  // (inline: on a path whose λ_min keeps falling it runs every step; the failure's
  // message out of line).
  TAYLORIK_INLINE bool watch(const JointMap& qk, bool may_stop) {
    const double lmin = watch_.value(A_, chol_, k_);
    if (lmin < min_eigen_) {
      min_eigen_ = lmin;
      min_step_ = k_;
      J_at_min_ = J_;
    }
    // Near the threshold the decision is taken on the exact value ("near":
    // within twice the threshold plus the eigenvalue's noise, ~1e-8·σ_max).
    const double near = 2 * o_.singular_threshold + 1e-7 * std::sqrt(A_.trace());
    const double smin = lambda2_ == 0.0 && std::sqrt(std::max(0.0, lmin)) < near
                            ? exact_singular_value(J_)
                            : std::numeric_limits<double>::infinity();
    if (may_stop && smin < o_.singular_threshold) return singular(qk, smin);
    return true;
  }

  bool singular(const JointMap& qk, double smin) {
    singular_value_ = smin;
    return fail(Status::singular, "the task Jacobian is singular at " + at() + ", q = " + vec_str(qk) +
                                      ": smallest singular value " + str(smin) +
                                      " < singular_threshold = " + str(o_.singular_threshold) +
                                      "; pass damping > 0 to carry on with damped least squares");
  }

  // The exact smallest singular value of a task Jacobian, by SVD: the
  // eigenvalue of J Jᵀ carries an absolute error of about ε·σ_max², which is
  // noise for σ_min below √ε·σ_max. Dynamic-size (called rarely, and one SVD
  // instantiation instead of one per size keeps the compile time sane), on
  // storage sized at construction: no allocation in a step.
  double exact_singular_value(const TaskJacobian& Jq) {
    if (n_ < M) return 0.0;
    Jd_ = Jq;
    svd_.compute(Jd_);
    return svd_.singularValues().minCoeff();
  }

  // u_k = Σ objectives' velocities at q_k, and its null-space part (I − J⁺J) u_k
  // through the step's factor of J Jᵀ (+ λ² I: with damping the matching
  // damped projector I − Jᵀ(JJᵀ + λ²I)⁻¹J).
  TAYLORIK_INLINE bool objectives_velocity(const double* q, double t) {
    has_u_ = !o_.objectives.empty();
    return !has_u_ || add_objectives(q, t);
  }

  bool add_objectives(const double* q, double t) {
    u_.setZero();
    const ObjectiveContext ctx{robot_, q, q0_.data(), t};
    for (const auto& obj : o_.objectives) {
      obj->add_velocity(ctx, u_.data());
      if (!u_.allFinite()) {
        return fail(Status::diverged, "objective " + obj->name() + " gave a non-finite velocity at " + at());
      }
    }
    null_ = u_;
    null_.noalias() -= J_.transpose() * chol_.solve(J_ * u_);
    return true;
  }

  bool within_limits(const JointVector& q) const {
    for (int i = 0; i < n_; ++i) {
      if (q(i) < robot_.lower()(i) || q(i) > robot_.upper()(i)) return false;
    }
    return true;
  }

  // Saturation in the null space (SNS; Flacco, De Luca and Khatib 2015), on
  // the step's increment d = q_{k+1} − base: the joint that oversteps its
  // limit most is put on the limit and left out (W), and the task is solved
  // again with the others, d = d_N + (JW)⁺(r − J d_N) + bσ (I − (JW)⁺J) W u,
  // until every joint is inside; (JW)⁺ = W Jᵀ(J W Jᵀ + λ²I)⁻¹ has zero rows at
  // the saturated joints, so J d = r still holds while J W keeps full rank.
  bool saturate(const TaskVector& r, double bsigma, const JointMap& qk) {
    saturated_ = true;
    // a non-finite ṗ_k (e_k is finite by now): a relaxed clamp below would make the
    // step finite and hide it from the guards, and so from plan()'s check of the samples
    if (!r.allFinite()) {
      return fail(Status::diverged,
                  "the run diverged at " + at() + ": the task's velocity term is not finite");
    }
    lo_ = robot_.lower() - base_;
    hi_ = robot_.upper() - base_;
    free_.setOnes();
    dN_.setZero();
    for (int round = 0; round <= n_; ++round) {
      int worst = -1;
      double excess = 0.0;
      for (int i = 0; i < n_; ++i) {
        const double over = std::max(lo_(i) - d_(i), d_(i) - hi_(i));
        if (free_(i) > 0.0 && over > excess) {
          excess = over;
          worst = i;
        }
      }
      if (worst < 0) return true;
      free_(worst) = 0.0;
      dN_(worst) = std::clamp(d_(worst), lo_(worst), hi_(worst));
      // (J W)(J W)ᵀ + λ² I and the re-solve
      Jw_ = J_ * free_.asDiagonal();
      Aw_.noalias() = Jw_ * Jw_.transpose();
      // feasible while the free joints keep J W of full rank: judged before
      // damping, whose λ²I would pass any rank test on its own
      cholw_.compute(Aw_);
      const double scale = J_.squaredNorm() / M;
      const bool feasible = cholw_.ok() && cholw_.determinant() > 1e-12 * std::pow(scale, M);
      if (feasible && lambda2_ > 0.0) {
        Aw_.diagonal().array() += lambda2_;
        cholw_.compute(Aw_);
      }
      if (!feasible) {
        if (limits_->infeasible() == objectives::JointLimits::Infeasible::relax) {
          d_ = d_.cwiseMax(lo_).cwiseMin(hi_);  // the limits win; the task gives way this step
          return true;
        }
        return fail(Status::limits, "joint '" + robot_.joint_names()[worst] + "' reaches its limit at " +
                                        at() + " (q = " + vec_str(qk) +
                                        ") where the task cannot be held with the other joints; "
                                        "JointLimits(infeasible='relax') gives up task accuracy instead");
      }
      d_ = dN_;
      d_.noalias() += Jw_.transpose() * cholw_.solve(r - J_ * dN_);
      if (has_u_) {
        const JointVector wu = free_.cwiseProduct(u_);
        d_ += bsigma * (wu - Jw_.transpose() * cholw_.solve(J_ * wu));
      }
    }
    return true;
  }

  // rk4 start-up: Eq. 4, q̇ = J⁺(q)(v − μ e) with Eq. 9's gain μ = h/σ, by the
  // classical Runge-Kutta method over [t_k, t_{k+1}], the desired motion
  // between the samples from midpoint().
  JointVector rate(const JointVector& q, const Reference& ref, double t) {
    task_rows(q.data(), ref, es_, vs_, Js_);
    TaskMatrix As = Js_ * Js_.transpose();
    As.diagonal().array() += lambda2_;
    chol_s_.compute(As);
    JointVector qd = Js_.transpose() * chol_s_.solve(vs_ - mu_ * es_);
    if (!o_.objectives.empty()) {  // + (I − J⁺J) u at this stage
      JointVector u = JointVector::Zero(n_);
      const ObjectiveContext ctx{robot_, q.data(), q0_.data(), t};
      for (const auto& obj : o_.objectives) obj->add_velocity(ctx, u.data());
      qd += u - Js_.transpose() * chol_s_.solve(Js_ * u);
    }
    return qd;
  }

  JointVector rk4_step(const JointMap& q, const Reference& a, const Reference& b) {
    const double dt = o_.sigma;
    const Reference m = midpoint(a, b, dt, task_->needs_rotation());
    const JointVector q0 = q;
    const double t = double(k_) * dt;
    const JointVector k1 = rate(q0, a, t);
    const JointVector k2 = rate(q0 + dt / 2 * k1, m, t + dt / 2);
    const JointVector k3 = rate(q0 + dt / 2 * k2, m, t + dt / 2);
    const JointVector k4 = rate(q0 + dt * k3, b, t + dt);
    return q0 + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }

  const int n_, s_;
  TaskJacobian J_, Js_, J_at_min_;
  Eigen::MatrixXd Jd_;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd_;
  TaskMatrix A_;
  TaskVector e_, v_, es_, vs_;
  SmallCholesky<M> chol_, chol_s_;
  MinEigenvalue<M> watch_;
  Eigen::Matrix<double, N, Eigen::Dynamic> history_;  // column per past q, head_ newest
  JointVector qnext_;
  // Eq. 3 and the saturation: u_k, (I − J⁺J)u_k, the increments over base
  JointVector u_, null_, dtask_, d_, dN_, lo_, hi_, free_, base_;
  TaskJacobian Jw_;
  TaskMatrix Aw_;
  SmallCholesky<M> cholw_;
  bool has_u_ = false, saturated_ = false;
  // the direct route of task_rows(): the chain, the task's axes, whether they are x, y, z
  const FlatChain* flat_ = nullptr;
  int axes_[3] = {0, 1, 2};
  bool xyz_ = false;
  Eigen::Matrix<double, 3, N> linear_;
  Eigen::Vector3d tip_ = Eigen::Vector3d::Zero();
  const double mu_;                      // Eq. 9's gain h/σ
  const double inv_sigma_, inv_bsigma_;  // 1/σ (the start-up's b = 1) and 1/(bσ)
};

template <int M>
std::unique_ptr<StepCore> make_for_rows(const Robot& robot, const PlanOptions& o) {
#ifdef TAYLORIK_DYNAMIC_SIZES_ONLY
  // Sanitizer builds: GCC takes many minutes over each instrumented copy.
  return std::make_unique<Core<M, Eigen::Dynamic>>(robot, o);
#else
  switch (robot.dof()) {  // the common arm sizes get fixed-size code
    case 5:
      return std::make_unique<Core<M, 5>>(robot, o);
    case 6:
      return std::make_unique<Core<M, 6>>(robot, o);
    case 7:
      return std::make_unique<Core<M, 7>>(robot, o);
    default:
      return std::make_unique<Core<M, Eigen::Dynamic>>(robot, o);
  }
#endif
}

}  // namespace

StepCore::StepCore(const Robot& robot, const PlanOptions& o)
    : robot_(robot),
      o_(o),
      task_(o.task),
      ws_(robot_, o.backend),
      lambda2_(o.damping * o.damping),
      threshold2_(o.singular_threshold * o.singular_threshold) {
  for (const auto& obj : o.objectives) {
    if (!obj) throw InvalidArgument("objectives holds an empty entry");
    const auto* limits = dynamic_cast<const objectives::JointLimits*>(obj.get());
    if (limits && limits->hard()) limits_ = limits;
  }
}

std::unique_ptr<StepCore> make_step_core(const Robot& robot, const PlanOptions& o) {
  o.validate(robot);
  switch (o.task->rows()) {
    case 1:
      return make_for_rows<1>(robot, o);
    case 2:
      return make_for_rows<2>(robot, o);
    case 3:
      return make_for_rows<3>(robot, o);
    case 5:
      return make_for_rows<5>(robot, o);
    case 6:
      return make_for_rows<6>(robot, o);
    default:
      throw InvalidArgument("task " + o.task->name() + " has " + std::to_string(o.task->rows()) +
                            " rows; the built-in sizes are 1, 2, 3, 5 and 6");
  }
}

}  // namespace detail

Stepper::Stepper(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q0, const PlanOptions& options)
    : core_(detail::make_step_core(robot, options)) {
  core_->reset(q0);
}
Stepper::~Stepper() = default;
Stepper::Stepper(Stepper&&) noexcept = default;
Stepper& Stepper::operator=(Stepper&&) noexcept = default;

namespace {
// A StepOutput of other sizes (not from make_output) is resized once.
void fit(StepOutput& out, int dof, int rows) {
  if (out.q.size() != dof) out.q.resize(dof);
  if (out.qdot.size() != dof) out.qdot.resize(dof);
  if (out.error.size() != rows) out.error.resize(rows);
}
}  // namespace

Status Stepper::step(const StepInput& in, StepOutput& out) {
  fit(out, core_->robot().dof(), core_->options().task->rows());
  const Status s = core_->step(in, nullptr, out.q.data(), out.error.data(), out.qdot.data());
  out.position = core_->position();
  return s;
}

Status Stepper::step(const StepInput& in, const Eigen::Ref<const Eigen::VectorXd>& q_measured,
                     StepOutput& out) {
  core_->robot().check_configuration(q_measured, "q_measured");
  fit(out, core_->robot().dof(), core_->options().task->rows());
  const Status s = core_->step(in, q_measured.data(), out.q.data(), out.error.data(), out.qdot.data());
  out.position = core_->position();
  return s;
}

Status Stepper::evaluate(const Reference& ref, StepOutput& out) {
  fit(out, core_->robot().dof(), core_->options().task->rows());
  const Status s = core_->evaluate(ref, out.error.data(), out.qdot.data());
  out.q = core_->q();
  out.position = core_->position();
  return s;
}
void Stepper::reset(const Eigen::Ref<const Eigen::VectorXd>& q0) { core_->reset(q0); }

StepOutput Stepper::make_output() const {
  StepOutput out;
  out.q = Eigen::VectorXd::Zero(core_->robot().dof());
  out.qdot = Eigen::VectorXd::Zero(core_->robot().dof());
  out.error = Eigen::VectorXd::Zero(core_->options().task->rows());
  out.position.setZero();
  return out;
}

Status Stepper::status() const { return core_->status(); }
const std::string& Stepper::message() const { return core_->message(); }
Eigen::Index Stepper::steps() const { return core_->steps(); }
bool Stepper::in_startup() const { return core_->steps() < core_->options().formula.steps() - 1; }
Eigen::VectorXd Stepper::q() const { return core_->q(); }
Eigen::Map<const Eigen::VectorXd> Stepper::error() const { return core_->error(); }
double Stepper::min_singular_value() const { return core_->exact_min_singular_value(); }
Eigen::Index Stepper::min_singular_step() const { return core_->min_singular_step(); }
const PlanOptions& Stepper::options() const { return core_->options(); }
const Robot& Stepper::robot() const { return core_->robot(); }

}  // namespace taylorik

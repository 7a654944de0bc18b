// Stepper, the one step plan() loops over: stepping by hand gives plan()'s
// rows bit for bit, closed loop with the step's own q is open loop, reset()
// starts over exactly, a failed step blocks until reset(), and the steps
// allocate nothing after construction.
//
// This file replaces the global allocation functions of the whole test binary
// (operator new/delete, and on glibc malloc & co.) with counting ones that
// forward to the C library; they count only while a CountAllocations is alive.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <kdl/jntarray.hpp>
#include <limits>
#include <memory>
#include <new>
#include <ostream>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "taylorik/plan.hpp"
#include "taylorik/stepper.hpp"
#include "taylorik/tasks/pose.hpp"
#include "taylorik/tasks/position.hpp"
#include "taylorik/workspace.hpp"

// ---- counting allocation functions ----

#if defined(__SANITIZE_ADDRESS__)
#define TAYLORIK_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
#define TAYLORIK_TEST_SANITIZED 1
#endif
#endif

namespace {
// Constant-initialised (before any allocation of the program), lock-free.
std::atomic<bool> g_counting{false};
std::atomic<long> g_news{0};     // operator new calls (all forms)
std::atomic<long> g_mallocs{0};  // malloc, calloc, realloc, memalign, posix_memalign, aligned_alloc
}  // namespace

#ifndef TAYLORIK_TEST_SANITIZED  // the sanitizers bring their own allocators

namespace {
void* counted_new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_news.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* counted_new_aligned(std::size_t n, std::align_val_t a) {
  if (g_counting.load(std::memory_order_relaxed)) g_news.fetch_add(1, std::memory_order_relaxed);
  const std::size_t al = std::max(static_cast<std::size_t>(a), sizeof(void*));
  void* p = nullptr;
  return posix_memalign(&p, al, n ? n : 1) == 0 ? p : nullptr;
}
}  // namespace

void* operator new(std::size_t n) {
  if (void* p = counted_new(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counted_new(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted_new(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted_new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  if (void* p = counted_new_aligned(n, a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  if (void* p = counted_new_aligned(n, a)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_new_aligned(n, a);
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_new_aligned(n, a);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

#if defined(__GLIBC__)
// Eigen's dynamic-size storage (VectorXd, MatrixXd) comes from std::malloc,
// not operator new, so counting new alone would miss the likeliest
// allocations in a step. glibc lets a program interpose malloc and friends;
// these count and forward to glibc's own allocator (its __libc_* entry
// points), so free() and malloc_usable_size() stay glibc's and remain valid.
#define TAYLORIK_TEST_COUNTS_MALLOC 1
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

static inline void count_malloc() {
  if (g_counting.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
}
void* malloc(std::size_t n) {
  count_malloc();
  return __libc_malloc(n);
}
void* calloc(std::size_t k, std::size_t n) {
  count_malloc();
  return __libc_calloc(k, n);
}
void* realloc(void* p, std::size_t n) {
  count_malloc();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t al, std::size_t n) {
  count_malloc();
  return __libc_memalign(al, n);
}
void* aligned_alloc(std::size_t al, std::size_t n) {
  count_malloc();
  return __libc_memalign(al, n);
}
int posix_memalign(void** out, std::size_t al, std::size_t n) {
  count_malloc();
  if (al % sizeof(void*) != 0 || (al & (al - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(al, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}  // extern "C"
#endif  // __GLIBC__

#endif  // TAYLORIK_TEST_SANITIZED

using taylorik::Backend;
using taylorik::InvalidArgument;
using taylorik::PlanOptions;
using taylorik::PlanResult;
using taylorik::PoseTask;
using taylorik::PositionTask;
using taylorik::Reference;
using taylorik::Robot;
using taylorik::RowMatrix;
using taylorik::Startup;
using taylorik::Status;
using taylorik::StepInput;
using taylorik::StepOutput;
using taylorik::Stepper;

namespace {

// Counts the allocations made while it is alive (the block it scopes).
class CountAllocations {
 public:
  CountAllocations() {
    g_news = 0;
    g_mallocs = 0;
    g_counting = true;
  }
  ~CountAllocations() { stop(); }
  void stop() { g_counting = false; }
  long news() const { return g_news; }
  long mallocs() const { return g_mallocs; }
};

Robot arm(const std::string& file, const char* base, const char* tip) {
  return Robot::from_urdf_file(std::string(TAYLORIK_URDF_DIR) + "/" + file, base, tip);
}
Robot puma560() { return arm("puma560.urdf", "base_link", "tool0"); }
Robot panda() { return arm("panda.urdf", "panda_link0", "panda_link8"); }
Robot planar5() { return arm("planar5.urdf", "base_link", "tool0"); }

// Franka's ready pose.
Eigen::VectorXd panda_ready() {
  Eigen::VectorXd q(7);
  q << 0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4;
  return q;
}

// The sampled desired motion: positions on x, y, z and, for pose tasks, the
// orientation (row-major 3×3 per row) and angular velocity.
struct Samples {
  RowMatrix p, pdot, R, omega;
  Eigen::Index rows() const { return p.rows(); }
};

// The astroid of test_planner.cpp / bench_core.cpp, anchored at the tip's start
// (x, y; z held), warp φ = 2π sin²(πt/2T), T = 10 s; the orientation held at
// q0's (R_d = R(q0), ω_d = 0).
Samples astroid(const Robot& r, const Eigen::VectorXd& q0, double a, double sigma, double T = 10.0) {
  const auto N = static_cast<Eigen::Index>(std::llround(T / sigma));
  const Eigen::Matrix4d T0 = r.pose(q0);
  const Eigen::Vector3d start = T0.topRightCorner<3, 1>();
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R0 = T0.topLeftCorner<3, 3>();
  Samples s{RowMatrix::Zero(N + 1, 3), RowMatrix::Zero(N + 1, 3), RowMatrix(N + 1, 9),
            RowMatrix::Zero(N + 1, 3)};
  for (Eigen::Index k = 0; k <= N; ++k) {
    const double tk = double(k) * sigma;
    const double phi = 2 * M_PI * std::pow(std::sin(M_PI * tk / (2 * T)), 2);
    const double dphi = M_PI * M_PI / T * std::sin(M_PI * tk / T);
    s.p(k, 0) = start(0) + a * std::pow(std::cos(phi), 3) - a;
    s.p(k, 1) = start(1) + a * std::pow(std::sin(phi), 3);
    s.p(k, 2) = start(2);
    s.pdot(k, 0) = -3 * a * std::pow(std::cos(phi), 2) * std::sin(phi) * dphi;
    s.pdot(k, 1) = 3 * a * std::pow(std::sin(phi), 2) * std::cos(phi) * dphi;
    s.R.row(k) = Eigen::Map<const Eigen::Matrix<double, 1, 9>>(R0.data());
  }
  return s;
}

// Sample k as plan() reads it.
Reference reference(const Samples& s, Eigen::Index k, bool rotation) {
  Reference ref;
  ref.p = s.p.row(k).transpose();
  ref.pdot = s.pdot.row(k).transpose();
  if (rotation) {
    ref.R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(s.R.row(k).data());
    ref.omega = s.omega.row(k).transpose();
  }
  return ref;
}

Reference poisoned() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Reference r;
  r.p.setConstant(nan);
  r.pdot.setConstant(nan);
  r.R.setConstant(nan);
  r.omega.setConstant(nan);
  return r;
}

// One configuration of a run.
struct RunCase {
  std::string label;
  bool pose;  // PoseTask(free_axis) on the panda, else PositionTask("xyz") on the puma560
  Startup startup;
  std::string free_axis = "";  // "" = the full pose

  Robot robot() const { return pose ? panda() : puma560(); }
  Eigen::VectorXd q0() const { return pose ? panda_ready() : Eigen::VectorXd::Zero(6); }
  Samples samples(const Robot& r) const { return astroid(r, q0(), pose ? 0.1 : 0.15, 0.01); }
  PlanOptions options() const {
    PlanOptions o;
    o.sigma = 0.01;
    o.h = 0.2;
    o.task = pose ? std::shared_ptr<const taylorik::Task>(std::make_shared<PoseTask>(free_axis))
                  : std::make_shared<PositionTask>("xyz");
    o.startup = startup;
    return o;
  }
};

void PrintTo(const RunCase& c, std::ostream* os) { *os << c.label; }

// A run stepped by hand, in plan()'s layout (row k: q_k, e_k, f(q_k)).
struct Trace {
  RowMatrix q, error, position;
  double min_singular_value = 0.0;
  Eigen::Index min_singular_step = -1;
};

// Steps s over all samples and evaluates the last one, as plan() does.
// StepInput::next carries the next sample while in_startup() and NaN otherwise
// (it must not be read then). With `measure`, the closed-loop step is taken
// with q_measured = measure(k, q_k).
template <class Measure>
Trace step_through(Stepper& s, const Samples& smp, bool rotation, Measure measure) {
  const Eigen::Index N = smp.rows() - 1;
  Trace run{RowMatrix(N + 1, s.robot().dof()), RowMatrix(N + 1, s.options().task->rows()),
            RowMatrix(N + 1, 3)};
  StepInput in;
  StepOutput out = s.make_output();
  Eigen::VectorXd qk = s.q();
  for (Eigen::Index k = 0; k < N; ++k) {
    in.now = reference(smp, k, rotation);
    in.next = s.in_startup() ? reference(smp, k + 1, rotation) : poisoned();
    Status st;
    if constexpr (std::is_same_v<Measure, std::nullptr_t>) {
      st = s.step(in, out);
    } else {
      const Eigen::VectorXd qm = measure(k, qk);
      st = s.step(in, qm, out);
      qk = qm;
    }
    run.q.row(k) = qk.transpose();
    run.error.row(k) = out.error.transpose();
    run.position.row(k) = out.position.transpose();
    EXPECT_EQ(st, Status::ok) << "step " << k << ": " << s.message();
    if (st != Status::ok) return run;
    qk = out.q;
  }
  run.q.row(N) = qk.transpose();
  EXPECT_EQ(s.evaluate(reference(smp, N, rotation), out), Status::ok) << s.message();
  EXPECT_EQ(out.q, qk);  // evaluate() writes q_k
  run.error.row(N) = out.error.transpose();
  run.position.row(N) = out.position.transpose();
  run.min_singular_value = s.min_singular_value();
  run.min_singular_step = s.min_singular_step();
  return run;
}

Trace step_through(Stepper& s, const Samples& smp, bool rotation) {
  return step_through(s, smp, rotation, nullptr);
}

// First row where A and B differ in any bit (operator==), or −1.
Eigen::Index first_difference(const RowMatrix& A, const RowMatrix& B) {
  if (A.rows() != B.rows() || A.cols() != B.cols()) return 0;
  for (Eigen::Index k = 0; k < A.rows(); ++k) {
    if (A.row(k) != B.row(k)) return k;
  }
  return -1;
}

void expect_identical(const Trace& a, const Trace& b) {
  EXPECT_EQ(first_difference(a.q, b.q), -1) << "q";
  EXPECT_EQ(first_difference(a.error, b.error), -1) << "error";
  EXPECT_EQ(first_difference(a.position, b.position), -1) << "position";
  EXPECT_EQ(a.min_singular_value, b.min_singular_value);
  EXPECT_EQ(a.min_singular_step, b.min_singular_step);
}

class StepperRun : public ::testing::TestWithParam<RunCase> {};

}  // namespace

TEST_P(StepperRun, StepsGivePlansRowsBitForBit) {
  const RunCase& c = GetParam();
  const Robot r = c.robot();
  const Samples smp = c.samples(r);
  const PlanOptions o = c.options();
  const PlanResult batch = c.pose ? taylorik::plan(r, smp.p, smp.pdot, smp.R, smp.omega, c.q0(), o)
                                  : taylorik::plan(r, smp.p, smp.pdot, c.q0(), o);
  Stepper s(r, c.q0(), o);
  const Trace run = step_through(s, smp, c.pose);
  // The same step on the same inputs: no tolerance.
  EXPECT_EQ(first_difference(run.q, batch.q), -1);
  EXPECT_EQ(first_difference(run.error, batch.error), -1);
  // plan() stores e_k only and gives the tip as p_k + e_k, the stepper's f(q_k) to within
  // one rounding (exactly, where f and p are within a factor 2: f − p is then exact, by
  // Sterbenz's lemma); all three axes are position rows here
  EXPECT_LE((run.position - batch.actual).cwiseAbs().maxCoeff(),
            std::numeric_limits<double>::epsilon() * run.position.cwiseAbs().maxCoeff());
  EXPECT_EQ(run.min_singular_value, batch.min_singular_value);
  EXPECT_EQ(run.min_singular_step, batch.min_singular_step);
  EXPECT_EQ(s.steps(), smp.rows() - 1);
  std::printf("[ info     ] %s: %ld steps, max |e| %.3g, min singular value %.4g at step %ld\n",
              c.label.c_str(), long(s.steps()), batch.error.rowwise().norm().maxCoeff(),
              batch.min_singular_value, long(batch.min_singular_step));
}

namespace {
// A PositionTask behind a Task of another type: the step cannot see that it is
// one and takes the general route (Workspace and the virtual evaluate()).
class OpaquePositionTask final : public taylorik::Task {
 public:
  explicit OpaquePositionTask(const std::string& axes) : inner_(axes) {}
  int rows() const override { return inner_.rows(); }
  int position_rows() const override { return inner_.position_rows(); }
  std::vector<int> position_axes() const override { return inner_.position_axes(); }
  bool needs_rotation() const override { return false; }
  std::string name() const override { return "Opaque" + inner_.name(); }
  void evaluate(const taylorik::Workspace& ws, const Reference& ref, double* e, double* v,
                double* J) const override {
    inner_.evaluate(ws, ref, e, v, J);
  }

 private:
  PositionTask inner_;
};
}  // namespace

// The step reads a PositionTask straight from the one-pass chain: the same
// bits as through the Task interface, for every axis order and both start-ups.
TEST(StepperDirectRoute, PositionTaskGivesTheTaskInterfacesBits) {
  const Robot r = puma560();
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(6);
  const Samples smp = astroid(r, q0, 0.15, 0.01);
  for (const std::string axes : {"xyz", "zyx", "xz", "y"}) {
    for (const Startup startup : {Startup::euler, Startup::rk4}) {
      RowMatrix p(smp.rows(), axes.size()), pdot(smp.rows(), axes.size());
      for (std::size_t i = 0; i < axes.size(); ++i) {
        p.col(i) = smp.p.col(axes[i] - 'x');
        pdot.col(i) = smp.pdot.col(axes[i] - 'x');
      }
      PlanOptions o;
      o.sigma = 0.01;
      o.h = 0.2;
      o.startup = startup;
      o.task = std::make_shared<PositionTask>(axes);
      const PlanResult direct = taylorik::plan(r, p, pdot, q0, o);
      o.task = std::make_shared<OpaquePositionTask>(axes);
      const PlanResult general = taylorik::plan(r, p, pdot, q0, o);
      const std::string what = axes + (startup == Startup::rk4 ? ", rk4" : ", euler");
      EXPECT_EQ(first_difference(direct.q, general.q), -1) << what;
      EXPECT_EQ(first_difference(direct.error, general.error), -1) << what;
      EXPECT_EQ(first_difference(direct.actual, general.actual), -1) << what;
      EXPECT_EQ(first_difference(direct.qdot, general.qdot), -1) << what;
      EXPECT_EQ(direct.min_singular_value, general.min_singular_value) << what;
      EXPECT_GT(direct.error.rowwise().norm().maxCoeff(), 0.0) << what;  // a run that moved
    }
  }
}

TEST_P(StepperRun, ClosedLoopOnItsOwnQIsOpenLoop) {
  const RunCase& c = GetParam();
  const Robot r = c.robot();
  const Samples smp = c.samples(r);
  Stepper open(r, c.q0(), c.options()), closed(r, c.q0(), c.options());
  const Trace a = step_through(open, smp, c.pose);
  const Trace b = step_through(closed, smp, c.pose, [](Eigen::Index, const Eigen::VectorXd& q) { return q; });
  expect_identical(a, b);
}

TEST_P(StepperRun, ClosedLoopOnNoisyMeasurementsDiffersAndStaysBounded) {
  // q_measured = q_k + δ_k, |δ_k,i| ≤ 1e-4 rad uniform (k ≥ 1). Linearised
  // (the paper's argument), the measured error obeys
  //   ẽ_{k+1} = Σ_j a_j(k) ẽ_{k−j} + τ_k + J_{k+1} δ_{k+1},
  // a_j the error recurrence's coefficients (Euler's 1 − h or rk4's
  // Σ (−h)^i/i! during the start-up, then c_0 − h, c_1, …, c_{s−1}), τ_k the
  // open-loop truncation. So max ‖ẽ_k‖ ≤ max ‖e_k^open‖ + G · max ‖J_k δ_k‖,
  // G the largest ℓ1 norm of the recurrence's response to a unit impulse.
  // A factor 2 covers what the linearisation drops (J varying over the s
  // steps of the history, O(σ|q̇|) relative, and f'' δ² ~ 1e-8 relative).
  const RunCase& c = GetParam();
  const Robot r = c.robot();
  const Samples smp = c.samples(r);
  const PlanOptions o = c.options();
  const Eigen::Index N = smp.rows() - 1;
  Stepper open(r, c.q0(), o), closed(r, c.q0(), o);
  const Trace a = step_through(open, smp, c.pose);
  std::mt19937 gen(23);
  std::uniform_real_distribution<double> u(-1e-4, 1e-4);
  taylorik::Workspace ws(r);
  double max_Jdelta = 0.0;
  const Trace b = step_through(closed, smp, c.pose, [&](Eigen::Index k, const Eigen::VectorXd& q) {
    if (k == 0) return q;
    Eigen::VectorXd d(q.size());
    for (Eigen::Index i = 0; i < d.size(); ++i) d(i) = u(gen);
    const Eigen::VectorXd qm = q + d;
    // the task Jacobian at the measured q, from the task itself
    ws.update(qm.data(), o.task->needs_rotation());
    Eigen::VectorXd e(o.task->rows()), v(o.task->rows());
    Eigen::MatrixXd J(o.task->rows(), r.dof());
    o.task->evaluate(ws, reference(smp, k, c.pose), e.data(), v.data(), J.data());
    max_Jdelta = std::max(max_Jdelta, (J * d).norm());
    return qm;
  });
  ASSERT_EQ(closed.status(), Status::ok) << closed.message();
  EXPECT_GE(first_difference(a.q, b.q), 1);  // q_0 is the same, the rest is not
  // G of the time-varying error recurrence, impulse at every step j.
  const std::vector<double>& cf = o.formula.c();
  const int s = o.formula.steps();
  const double h = o.h;
  const double rk4 = 1 - h + h * h / 2 - h * h * h / 6 + h * h * h * h / 24;
  double G = 0.0;
  for (Eigen::Index j = 0; j <= N; ++j) {
    std::vector<double> g(N + 1, 0.0);
    g[j] = 1.0;
    double sum = 1.0;
    for (Eigen::Index k = j; k < N; ++k) {
      double next = 0.0;
      if (k < s - 1) {
        next = (c.startup == Startup::rk4 ? rk4 : 1 - h) * g[k];
      } else {
        for (int i = 0; i < s; ++i) next += (cf[i] - (i == 0 ? h : 0.0)) * (k - i >= 0 ? g[k - i] : 0.0);
      }
      g[k + 1] = next;
      sum += std::abs(next);
    }
    G = std::max(G, sum);
  }
  const double open_max = a.error.rowwise().norm().maxCoeff();
  const double closed_max = b.error.rowwise().norm().maxCoeff();
  const double bound = 2 * (open_max + G * max_Jdelta);
  EXPECT_LE(closed_max, bound);
  EXPECT_GT(closed_max, open_max);  // the noise, not the scheme's truncation, dominates
  std::printf(
      "[ info     ] %s: open-loop max |e| %.3g, noisy closed loop %.3g <= bound %.3g (G = %.3g, "
      "max |J delta| %.3g)\n",
      c.label.c_str(), open_max, closed_max, bound, G, max_Jdelta);
}

TEST_P(StepperRun, ResetReproducesTheFirstRun) {
  const RunCase& c = GetParam();
  const Robot r = c.robot();
  const Samples smp = c.samples(r);
  Stepper s(r, c.q0(), c.options());
  const Trace first = step_through(s, smp, c.pose);
  // Leave the state elsewhere: a run from another q0, stopped half way.
  Eigen::VectorXd other = c.q0();
  other(1) += 0.05;
  s.reset(other);
  const Samples half = astroid(r, other, 0.05, 0.01, 5.0);
  step_through(s, half, c.pose);
  // and start over
  s.reset(c.q0());
  EXPECT_EQ(s.steps(), 0);
  EXPECT_TRUE(s.in_startup());
  EXPECT_EQ(s.status(), Status::ok);
  EXPECT_EQ(s.q(), c.q0());
  const Trace again = step_through(s, smp, c.pose);
  expect_identical(first, again);
}

TEST_P(StepperRun, MinSingularValueIsThatOfTheTaskJacobianMet) {
  // min_singular_value(): "smallest singular value of the task Jacobian met
  // so far (exact, by an SVD at the step of the smallest watched eigenvalue)".
  // The task Jacobian at step k is the one the step used: J(q_k; reference_k)
  // (for an orientation task it depends on R_d: J_l⁻¹(e_R) J_ω, or the rows
  // (u × b_i)ᵀ J_ω). Recomputed here by SVD at every sample, its minimum must
  // be the reported value: the same SVD of the same matrix at the reported
  // step, and the watch picks that step by λ_min(J Jᵀ) to ~100 ε·tr(J Jᵀ),
  // i.e. σ_min to ~100·2.2e-16·5/(2·0.1) ≈ 1e-12 (tr ≲ 5, σ_min ≳ 0.1 here).
  const RunCase& c = GetParam();
  const Robot r = c.robot();
  const Samples smp = c.samples(r);
  const PlanOptions o = c.options();
  Stepper s(r, c.q0(), o);
  const Trace run = step_through(s, smp, c.pose);
  taylorik::Workspace ws(r);
  auto sigma_min = [&](Eigen::Index k) {
    const Eigen::VectorXd q = run.q.row(k).transpose();
    ws.update(q.data(), o.task->needs_rotation());
    Eigen::VectorXd e(o.task->rows()), v(o.task->rows());
    Eigen::MatrixXd J(o.task->rows(), r.dof());
    o.task->evaluate(ws, reference(smp, k, c.pose), e.data(), v.data(), J.data());
    return Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues().minCoeff();
  };
  double lowest = std::numeric_limits<double>::infinity();
  Eigen::Index at = -1;
  for (Eigen::Index k = 0; k < smp.rows(); ++k) {
    const double v = sigma_min(k);
    if (v < lowest) {
      lowest = v;
      at = k;
    }
  }
  const double reported = s.min_singular_value();
  EXPECT_NEAR(reported, sigma_min(s.min_singular_step()), 1e-12)
      << "at the reported step " << s.min_singular_step();
  EXPECT_NEAR(reported, lowest, 1e-12)
      << "lowest at step " << at << ", reported step " << s.min_singular_step();
  std::printf(
      "[ info     ] %s: reported min singular value %.6g at step %ld; SVD of the task Jacobian there "
      "%.6g, lowest over the run %.6g at step %ld\n",
      c.label.c_str(), reported, long(s.min_singular_step()), sigma_min(s.min_singular_step()), lowest,
      long(at));
}

TEST_P(StepperRun, OnlyTheRk4StartupReadsNext) {
  // StepInput::next is "read only by the rk4 start-up": poisoned (NaN) during
  // the start-up, an rk4 run must notice and an Euler run must not.
  const RunCase& c = GetParam();
  const Robot r = c.robot();
  const Samples smp = c.samples(r);
  Stepper s(r, c.q0(), c.options());
  StepInput in;
  StepOutput out = s.make_output();
  in.now = reference(smp, 0, c.pose);
  in.next = poisoned();
  ASSERT_TRUE(s.in_startup());
  const Status st = s.step(in, out);
  if (c.startup == Startup::rk4) {
    EXPECT_EQ(st, Status::diverged) << "the rk4 start-up did not read StepInput::next";
  } else {
    EXPECT_EQ(st, Status::ok) << s.message();
    EXPECT_TRUE(out.q.allFinite());
  }
}

INSTANTIATE_TEST_SUITE_P(Astroid, StepperRun,
                         ::testing::Values(RunCase{"puma560_PositionTask_xyz_euler", false, Startup::euler},
                                           RunCase{"puma560_PositionTask_xyz_rk4", false, Startup::rk4},
                                           RunCase{"panda_PoseTask_full_euler", true, Startup::euler},
                                           RunCase{"panda_PoseTask_full_rk4", true, Startup::rk4},
                                           RunCase{"panda_PoseTask_free_x_euler", true, Startup::euler, "x"},
                                           RunCase{"panda_PoseTask_free_z_euler", true, Startup::euler, "z"}),
                         [](const ::testing::TestParamInfo<RunCase>& info) { return info.param.label; });

TEST(StepperSingularValue, FreeToolAxisAlongABaseAxisIsNotReportedSingular) {
  // The panda in its ready pose but q7 = π/2: the tool x axis is −y of the
  // base. PoseTask("x") holds it with the rows (u × b_i)ᵀ J_ω, b_1, b_2 the
  // desired frame's y and z axes, here R_d = R(q0): b_1 = −x, b_2 = −z of the
  // base, so u × b_i = −z, x and the task Jacobian is far from singular. Were
  // it formed with R_d = I instead, b_1 = y ∥ u and row 3 would vanish.
  const Robot r = panda();
  Eigen::VectorXd q0 = panda_ready();
  q0(6) = M_PI / 2;
  const Eigen::Matrix4d T0 = r.pose(q0);
  ASSERT_LT((T0.block<3, 1>(0, 0) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-12);  // tool x = −y
  PlanOptions o;
  o.sigma = 0.01;
  o.h = 0.2;
  o.task = std::make_shared<PoseTask>("x");
  Reference ref;
  ref.p = T0.topRightCorner<3, 1>();
  ref.R = T0.topLeftCorner<3, 3>();
  // the task Jacobian the step uses, and its smallest singular value
  taylorik::Workspace ws(r);
  ws.update(q0.data(), true);
  Eigen::VectorXd e(5), v(5);
  Eigen::MatrixXd J(5, 7);
  o.task->evaluate(ws, ref, e.data(), v.data(), J.data());
  const double truth = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues().minCoeff();
  ASSERT_GT(truth, 0.1);
  // Stepper: evaluate() watches q_0; the reported minimum is an SVD of the same J
  // (1e-12: the same SVD of the same matrix, to rounding).
  Stepper s(r, q0, o);
  StepOutput out = s.make_output();
  ASSERT_EQ(s.evaluate(ref, out), Status::ok) << s.message();
  EXPECT_NEAR(s.min_singular_value(), truth, 1e-12) << "Stepper::min_singular_value()";
  // plan(): the tip held still at q0's pose for 10 samples
  const Eigen::Index rows = 11;
  RowMatrix p(rows, 3), pdot = RowMatrix::Zero(rows, 3), R(rows, 9), omega = RowMatrix::Zero(rows, 3);
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Rrow = ref.R;
  for (Eigen::Index k = 0; k < rows; ++k) {
    p.row(k) = ref.p.transpose();
    R.row(k) = Eigen::Map<const Eigen::Matrix<double, 1, 9>>(Rrow.data());
  }
  const PlanResult res = taylorik::plan(r, p, pdot, R, omega, q0, o);
  EXPECT_NEAR(res.min_singular_value, truth, 1e-12) << "PlanResult::min_singular_value";
  // for the diagnosis: the same J formed with a default Reference (R_d = I)
  o.task->evaluate(ws, Reference(), e.data(), v.data(), J.data());
  const double with_identity = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues().minCoeff();
  std::printf(
      "[ info     ] smallest singular value of PoseTask('x')'s Jacobian %.6g (%.6g with R_d = I); "
      "Stepper reports %.6g, plan() %.6g\n",
      truth, with_identity, s.min_singular_value(), res.min_singular_value);
}

// ---- failures ----

TEST(StepperFailure, SingularStepBlocksFurtherStepsUntilReset) {
  // The planar arm stretched out (q0 = 0): the x row of J vanishes, so an
  // undamped step from it is singular at step 0.
  const Robot r = planar5();
  PlanOptions o;
  o.sigma = 0.01;
  o.h = 0.15;
  o.task = std::make_shared<PositionTask>("xy");
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(5);
  Stepper s(r, q0, o);
  StepInput in;
  in.now.p.head<2>() = r.pose(q0).block<2, 1>(0, 3);
  StepOutput out = s.make_output();
  EXPECT_EQ(s.status(), Status::ok);
  EXPECT_EQ(s.message(), "");
  EXPECT_EQ(s.step(in, out), Status::singular);
  EXPECT_EQ(s.status(), Status::singular);
  EXPECT_EQ(s.steps(), 0);  // no step was taken
  const std::string why = s.message();
  EXPECT_NE(why.find("singular"), std::string::npos) << why;
  EXPECT_NE(why.find("step 0"), std::string::npos) << why;
  EXPECT_NE(why.find("damping"), std::string::npos) << why;  // says how to carry on
  // every further step throws, open and closed loop, and says why
  for (int attempt = 0; attempt < 2; ++attempt) {
    try {
      s.step(in, out);
      ADD_FAILURE() << "step() after a failed step did not throw";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("reset"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(s.step(in, q0, out), InvalidArgument);
  EXPECT_EQ(s.status(), Status::singular);
  EXPECT_EQ(s.message(), why);
  // reset clears it: from a bent arm the same step works
  const Eigen::VectorXd bent = Eigen::VectorXd::Constant(5, M_PI / 18);
  s.reset(bent);
  EXPECT_EQ(s.status(), Status::ok);
  EXPECT_EQ(s.message(), "");
  in.now.p.head<2>() = r.pose(bent).block<2, 1>(0, 3);
  EXPECT_EQ(s.step(in, out), Status::ok) << s.message();
  EXPECT_EQ(s.steps(), 1);
  // and reset to the singular q0 fails again the same way
  s.reset(q0);
  in.now.p.head<2>() = r.pose(q0).block<2, 1>(0, 3);
  EXPECT_EQ(s.step(in, out), Status::singular);
  EXPECT_EQ(s.message(), why);
}

TEST(StepperFailure, DivergedStepBlocksFurtherStepsUntilReset) {
  // The error guard: ‖e_k‖ > ‖e_0‖ + max_error_growth. The reference jumps by
  // 0.5 m at step 6 with max_error_growth = 0.1 m.
  const Robot r = puma560();
  PlanOptions o;
  o.sigma = 0.01;
  o.h = 0.2;
  o.max_error_growth = 0.1;
  o.startup = taylorik::Startup::euler;  // steps without the next sample
  const Eigen::VectorXd q0 = Eigen::VectorXd::Constant(6, 0.3);
  Stepper s(r, q0, o);
  StepInput in;
  in.now.p = r.pose(q0).topRightCorner<3, 1>();
  StepOutput out = s.make_output();
  for (int k = 0; k < 6; ++k) ASSERT_EQ(s.step(in, out), Status::ok) << s.message();
  in.now.p.x() += 0.5;
  EXPECT_EQ(s.step(in, out), Status::diverged);
  EXPECT_EQ(s.status(), Status::diverged);
  EXPECT_EQ(s.steps(), 6);
  const std::string why = s.message();
  EXPECT_NE(why.find("diverged"), std::string::npos) << why;
  EXPECT_NE(why.find("step 6"), std::string::npos) << why;
  EXPECT_NE(why.find("max_error_growth"), std::string::npos) << why;
  EXPECT_THROW(s.step(in, out), InvalidArgument);
  s.reset(q0);
  in.now.p = r.pose(q0).topRightCorner<3, 1>();
  EXPECT_EQ(s.step(in, out), Status::ok) << s.message();
}

// ---- allocation ----

namespace {

struct AllocCase {
  std::string label;
  bool pose;  // PoseTask() on the panda, else PositionTask("xyz") on the puma560
  Startup startup;
  bool closed_loop;
  Backend backend;
  // Within about twice this of the smallest singular value, an undamped step
  // decides on an exact SVD of J (stepper.cpp, factor_and_watch).
  double singular_threshold = 1e-4;
};

void PrintTo(const AllocCase& c, std::ostream* os) { *os << c.label; }

class StepperAllocation : public ::testing::TestWithParam<AllocCase> {};

}  // namespace

TEST_P(StepperAllocation, ThousandStepsAllocateNothing) {
#ifdef TAYLORIK_TEST_SANITIZED
  GTEST_SKIP() << "the sanitizers' allocators are not replaced";
#endif
  const AllocCase& c = GetParam();
  const RunCase rc{c.label, c.pose, c.startup};
  const Robot r = rc.robot();
  PlanOptions o = rc.options();  // Taylor
  o.backend = c.backend;
  o.singular_threshold = c.singular_threshold;
  const Eigen::Index steps = 1000;
  const Samples smp = astroid(r, rc.q0(), c.pose ? 0.1 : 0.15, 0.01, double(steps) * 0.01);
  ASSERT_EQ(smp.rows(), steps + 1);
  // Everything the block needs is made beforehand.
  std::vector<StepInput> in(steps + 1);
  for (Eigen::Index k = 0; k <= steps; ++k) {
    in[k].now = reference(smp, k, c.pose);
    if (k < steps) in[k].next = reference(smp, k + 1, c.pose);
  }
  Stepper s(r, rc.q0(), o);
  StepOutput out = s.make_output();
  Eigen::VectorXd measured = rc.q0();
  long failures = 0;
  long news = 0, mallocs = 0;
  {
    CountAllocations count;
    for (Eigen::Index k = 0; k < steps; ++k) {
      const Status st = c.closed_loop ? s.step(in[k], measured, out) : s.step(in[k], out);
      failures += st != Status::ok;
      if (c.closed_loop) measured = out.q;  // same size: a copy, no allocation
    }
    failures += s.evaluate(in[steps].now, out) != Status::ok;
    count.stop();
    news = count.news();
    mallocs = count.mallocs();
  }
  EXPECT_EQ(failures, 0) << s.message();
  EXPECT_EQ(s.steps(), steps);
  EXPECT_EQ(news, 0) << "operator new calls in " << steps << " steps";
#ifdef TAYLORIK_TEST_COUNTS_MALLOC
  EXPECT_EQ(mallocs, 0) << "malloc-family calls in " << steps << " steps";
#endif
  std::printf("[ info     ] %s: %ld operator new, %ld malloc in %ld steps\n", c.label.c_str(), news, mallocs,
              long(steps));
}

TEST(StepperAllocation, TheCounterSeesEveryKindOfAllocation) {
  // Positive controls for the counting itself: a std::vector goes through
  // operator new; an Eigen::VectorXd through malloc; Stepper::q() returns a
  // VectorXd made inside the (static) library; a KDL::JntArray is allocated
  // inside the shared libkdl. Nothing is counted outside the block.
#ifdef TAYLORIK_TEST_SANITIZED
  GTEST_SKIP() << "the sanitizers' allocators are not replaced";
#endif
  const Robot r = puma560();
  const Stepper s(r, Eigen::VectorXd::Zero(6), PlanOptions());
  long news = 0, mallocs_test = 0, mallocs_library = 0, mallocs_kdl = 0;
  {
    CountAllocations count;
    std::vector<double> v(100);
    Eigen::VectorXd x(100);
    // keep the compiler from eliding the pairs of allocation and release
    asm volatile("" : : "g"(v.data()), "g"(x.data()) : "memory");
    news = count.news();
    mallocs_test = count.mallocs();
    const Eigen::VectorXd q = s.q();
    asm volatile("" : : "g"(q.data()) : "memory");
    mallocs_library = count.mallocs() - mallocs_test;
    const KDL::JntArray a(7);
    asm volatile("" : : "g"(a.data.data()) : "memory");
    mallocs_kdl = count.mallocs() - mallocs_test - mallocs_library;
    count.stop();
  }
  EXPECT_GE(news, 1);
#ifdef TAYLORIK_TEST_COUNTS_MALLOC
  EXPECT_GE(mallocs_test, 2);  // the vector's new forwards to malloc, and the VectorXd
  EXPECT_GE(mallocs_library, 1);
  EXPECT_GE(mallocs_kdl, 1);
#endif
  const long before = g_news.load();
  std::vector<double> outside(100);
  asm volatile("" : : "g"(outside.data()) : "memory");
  EXPECT_EQ(g_news.load(), before);
}

INSTANTIATE_TEST_SUITE_P(
    Taylor, StepperAllocation,
    ::testing::Values(
        AllocCase{"puma560_PositionTask_xyz", false, Startup::euler, false, Backend::onepass},
        AllocCase{"panda_PoseTask_full", true, Startup::euler, false, Backend::onepass},
        AllocCase{"puma560_PositionTask_xyz_rk4", false, Startup::rk4, false, Backend::onepass},
        AllocCase{"panda_PoseTask_full_rk4", true, Startup::rk4, false, Backend::onepass},
        AllocCase{"puma560_PositionTask_xyz_closed_loop", false, Startup::euler, true, Backend::onepass},
        AllocCase{"panda_PoseTask_full_closed_loop", true, Startup::euler, true, Backend::onepass},
        AllocCase{"puma560_PositionTask_xyz_kdl", false, Startup::euler, false, Backend::kdl},
        AllocCase{"panda_PoseTask_full_kdl", true, Startup::euler, false, Backend::kdl},
        // The puma560's smallest singular value on this path is 0.146 (at t = 5 s):
        // with singular_threshold = 0.1 the run carries on (0.146 > 0.1) but every
        // step with σ_min < 2·0.1 takes the exact-SVD branch.
        AllocCase{"puma560_PositionTask_xyz_near_threshold", false, Startup::euler, false, Backend::onepass,
                  0.1}),
    [](const ::testing::TestParamInfo<AllocCase>& info) { return info.param.label; });

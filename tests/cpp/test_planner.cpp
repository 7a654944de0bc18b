#include <gtest/gtest.h>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <thread>

#include "taylorik/plan.hpp"
#include "taylorik/tasks/position.hpp"

using taylorik::Formula;
using taylorik::PlanOptions;
using taylorik::Robot;
using taylorik::RowMatrix;

namespace {

Robot planar5() {
  return Robot::from_urdf_file(std::string(TAYLORIK_URDF_DIR) + "/planar5.urdf", "base_link", "tool0");
}

// docs/experiments.md's planar task: tricuspid a = 0.5 m, warp φ = 2π sin²(πt/2T), T = 10 s,
// anchored at the tip's start, task axes x, y.
struct Task {
  RowMatrix p, pdot;
};

Task tricuspid(const Robot& r, const Eigen::VectorXd& q0, double sigma, double T = 10.0) {
  const double a = 0.5;
  const auto N = static_cast<Eigen::Index>(std::llround(T / sigma));
  const Eigen::Vector3d start = r.pose(q0).topRightCorner<3, 1>();
  Task task{RowMatrix(N + 1, 2), RowMatrix(N + 1, 2)};
  for (Eigen::Index k = 0; k <= N; ++k) {
    const double t = double(k) * sigma;
    const double phi = 2 * M_PI * std::pow(std::sin(M_PI * t / (2 * T)), 2);
    const double dphi = M_PI * M_PI / T * std::sin(M_PI * t / T);
    task.p(k, 0) = start(0) + a * (2 * std::cos(phi) + std::cos(2 * phi)) - 3 * a;
    task.p(k, 1) = start(1) + a * (2 * std::sin(phi) - std::sin(2 * phi));
    task.pdot(k, 0) = a * (-2 * std::sin(phi) - 2 * std::sin(2 * phi)) * dphi;
    task.pdot(k, 1) = a * (2 * std::cos(phi) - 2 * std::cos(2 * phi)) * dphi;
  }
  return task;
}

PlanOptions options(const std::string& formula, double sigma, double h) {
  PlanOptions o;
  o.formula = Formula::by_name(formula);
  o.sigma = sigma;
  o.h = h;
  o.task = std::make_shared<taylorik::PositionTask>("xy");
  o.startup = taylorik::Startup::euler;  // the paper's Eq. 9, which the references write out
  return o;
}

double max_error(const Robot& r, const std::string& formula, double sigma) {
  const Eigen::VectorXd q0 = Eigen::VectorXd::Constant(5, M_PI / 18);
  const Task task = tricuspid(r, q0, sigma);
  const auto res = taylorik::plan(r, task.p, task.pdot, q0, options(formula, sigma, 0.15));
  return res.error.rowwise().norm().maxCoeff();
}

}  // namespace

TEST(Planner, MatchesAStraightforwardImplementationOfEq8) {
  // The paper's Eqs. 9 and 8 written out with an SVD-free but independent
  // pseudo-inverse (complete orthogonal decomposition) and Robot::pose/jacobian.
  const Robot r = planar5();
  const Eigen::VectorXd q0 = Eigen::VectorXd::Constant(5, M_PI / 18);
  const double sigma = 0.01, h = 0.15;
  const Task task = tricuspid(r, q0, sigma);
  const auto res = taylorik::plan(r, task.p, task.pdot, q0, options("taylor", sigma, h));
  const int steps = 300;
  std::vector<Eigen::VectorXd> q{q0};
  for (int k = 0; k < steps; ++k) {
    const Eigen::MatrixXd J = r.jacobian(q[k]).topRows(2);
    const Eigen::Vector2d e = r.pose(q[k]).block<2, 1>(0, 3) - task.p.row(k).transpose();
    const Eigen::MatrixXd Jpinv = J.completeOrthogonalDecomposition().pseudoInverse();
    if (k < 4) {
      q.push_back(q[k] + Jpinv * (sigma * task.pdot.row(k).transpose() - h * e));
    } else {
      q.push_back(5.0 / 24 * q[k] + 0.5 * q[k - 1] + 0.25 * q[k - 2] + q[k - 3] / 6.0 - q[k - 4] / 8.0 +
                  Jpinv * (2 * sigma * task.pdot.row(k).transpose() - h * e));
    }
    // Two ways of solving a well-conditioned 2×5 least-norm problem agree to
    // rounding; 300 stable steps amplify that by little.
    ASSERT_LT((res.q.row(k + 1).transpose() - q.back()).cwiseAbs().maxCoeff(), 1e-11) << "k = " << k;
  }
}

TEST(Planner, TaylorErrorFallsSixteenfoldWhenSigmaHalves) {
  const Robot r = planar5();
  const double ratio = max_error(r, "taylor", 0.005) / max_error(r, "taylor", 0.0025);
  // O(σ⁴): ratio 2⁴ = 16; the O(σ⁵) remainder shifts it, so accept a
  // measured slope of 4 ± 0.3, i.e. 2^3.7 … 2^4.3.
  EXPECT_GT(ratio, std::pow(2.0, 3.7));
  EXPECT_LT(ratio, std::pow(2.0, 4.3));
}

TEST(Planner, EulerErrorFallsFourfoldWhenSigmaHalves) {
  const Robot r = planar5();
  const double ratio = max_error(r, "euler", 0.005) / max_error(r, "euler", 0.0025);
  EXPECT_GT(ratio, std::pow(2.0, 1.7));  // O(σ²): slope 2 ± 0.3
  EXPECT_LT(ratio, std::pow(2.0, 2.3));
}

TEST(Planner, PaperMagnitudesOnThePlanarArm) {
  const Robot r = planar5();
  // The paper leaves path sizes open (docs/experiments.md's choices): agreement to a small factor.
  EXPECT_NEAR(std::log2(max_error(r, "taylor", 0.01) / 4.85427e-7), 0.0, 1.0);  // paper Fig. 2
  EXPECT_NEAR(std::log2(max_error(r, "euler", 0.01) / 8.32672e-4), 0.0, 1.0);   // paper Fig. 1
}

TEST(Planner, RejectsBadOptions) {
  const Robot r = planar5();
  const Eigen::VectorXd q0 = Eigen::VectorXd::Constant(5, M_PI / 18);
  const Task task = tricuspid(r, q0, 0.1);
  auto run = [&](PlanOptions o) { taylorik::plan(r, task.p, task.pdot, q0, o); };
  EXPECT_THROW(run(options("taylor", 0.0, 0.15)), taylorik::InvalidArgument);
  EXPECT_THROW(run(options("taylor", 0.1, 0.7)), taylorik::InvalidArgument);
  EXPECT_THROW(run(options("euler", 0.1, 2.0)), taylorik::InvalidArgument);
  PlanOptions wrong_axes = options("taylor", 0.1, 0.15);
  wrong_axes.task = std::make_shared<taylorik::PositionTask>("xyz");
  EXPECT_THROW(run(wrong_axes), taylorik::InvalidArgument);
  EXPECT_THROW(taylorik::plan(r, task.p.topRows(5), task.pdot.topRows(5), q0, options("taylor", 0.1, 0.15)),
               taylorik::InvalidArgument);
  EXPECT_THROW(taylorik::plan(r, task.p, task.pdot, Eigen::VectorXd::Zero(4), options("taylor", 0.1, 0.15)),
               taylorik::InvalidArgument);
}

TEST(Planner, StopsAtASingularityUnlessDamped) {
  const Robot r = planar5();
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(5);  // stretched out: x row of J vanishes
  const Task task = tricuspid(r, q0, 0.01);
  try {
    taylorik::plan(r, task.p, task.pdot, q0, options("taylor", 0.01, 0.15));
    FAIL() << "no SingularityError";
  } catch (const taylorik::SingularityError& e) {
    EXPECT_EQ(e.step, 0);
    EXPECT_LT(e.value, 1e-12);
  }
  PlanOptions damped = options("taylor", 0.01, 0.15);
  damped.damping = 0.05;
  const auto res = taylorik::plan(r, task.p, task.pdot, q0, damped);
  EXPECT_TRUE(res.q.allFinite());
  EXPECT_LT(res.min_singular_value, 1e-12);
  EXPECT_EQ(res.min_singular_step, 0);
}

TEST(Planner, OneRobotSharedByThreadsGivesIdenticalRuns) {
  // KDL joints cache poses in mutable members; each run must work on its own copy.
  const Robot r = planar5();
  const Eigen::VectorXd q0 = Eigen::VectorXd::Constant(5, M_PI / 18);
  const Task task = tricuspid(r, q0, 0.001);
  PlanOptions o = options("taylor", 0.001, 0.15);
  o.backend = taylorik::Backend::kdl;
  const auto ref = taylorik::plan(r, task.p, task.pdot, q0, o).q;
  std::vector<RowMatrix> out(4);
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) {
    threads.emplace_back([&, i] { out[i] = taylorik::plan(r, task.p, task.pdot, q0, o).q; });
  }
  for (auto& t : threads) t.join();
  for (const auto& q : out) EXPECT_EQ(q, ref);
}

TEST(Planner, SingularityErrorCarriesTheRowsDone) {
  const Robot r = planar5();
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(5);
  const Task task = tricuspid(r, q0, 0.01);
  try {
    taylorik::plan(r, task.p, task.pdot, q0, options("taylor", 0.01, 0.15));
    FAIL() << "no SingularityError";
  } catch (const taylorik::SingularityError& e) {
    ASSERT_EQ(e.partial.q.rows(), e.step + 1);
    EXPECT_EQ(e.partial.q.row(0), q0.transpose());
    EXPECT_EQ(e.partial.error.rows(), e.step + 1);
    EXPECT_TRUE(e.partial.error.allFinite());
  }
}

// A path that ends at the stretched-out (singular) configuration: the joints
// follow q(t) = q0 (1 − s(t)) with a rest-to-rest s from 0 to 1, the path is
// its tip p = f(q(t)), ṗ = J q̇. The last sample is the most singular one and
// must be the one the result reports.
TEST(Planner, LastSampleIsWatchedForSingularity) {
  const Robot r = planar5();
  const Eigen::VectorXd q0 = Eigen::VectorXd::Constant(5, 0.3);
  const double sigma = 0.01, T = 2.0;
  const auto N = static_cast<Eigen::Index>(std::llround(T / sigma));
  RowMatrix p(N + 1, 2), pdot(N + 1, 2);
  for (Eigen::Index k = 0; k <= N; ++k) {
    const double u = double(k) * sigma / T;
    const double s = u * u * (3 - 2 * u), ds = 6 * u * (1 - u) / T;
    const Eigen::VectorXd q = q0 * (1 - s), qdot = -q0 * ds;
    p.row(k) = r.pose(q).block<2, 1>(0, 3).transpose();
    pdot.row(k) = (r.jacobian(q).topRows<2>() * qdot).transpose();
  }
  PlanOptions o = options("taylor", sigma, 0.15);
  o.damping = 1e-3;  // carries on into the singularity
  const auto res = taylorik::plan(r, p, pdot, q0, o);
  EXPECT_EQ(res.min_singular_step, N);
  const Eigen::MatrixXd J_last = r.jacobian(res.q.row(N).transpose()).topRows<2>();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J_last);
  // the reported value is the SVD's at that sample, to rounding
  EXPECT_NEAR(res.min_singular_value, svd.singularValues().minCoeff(), 1e-12);
}

TEST(Planner, InterruptStopsTheRunWithTheRowsDone) {
  const Robot r = planar5();
  const Eigen::VectorXd q0 = Eigen::VectorXd::Constant(5, M_PI / 18);
  const Task task = tricuspid(r, q0, 0.001);  // 10,000 steps
  const PlanOptions o = options("taylor", 0.001, 0.15);
  const RowMatrix full = taylorik::plan(r, task.p, task.pdot, q0, o).q;
  int polls = 0;
  try {
    taylorik::plan(r, task.p, task.pdot, q0, o, [&] { return ++polls == 2; });
    FAIL() << "no Interrupted";
  } catch (const taylorik::Interrupted& e) {
    EXPECT_EQ(e.step, 2 * taylorik::kInterruptInterval);
    ASSERT_EQ(e.partial.q.rows(), e.step + 1);
    EXPECT_EQ(e.partial.q, full.topRows(e.step + 1));
    EXPECT_EQ(e.partial.error.rows(), e.step + 1);
  }
  polls = 0;
  taylorik::plan(r, task.p, task.pdot, q0, o, [&] { return ++polls < 0; });
  EXPECT_EQ(polls, 10000 / taylorik::kInterruptInterval);  // polled at 4096 and 8192
}

TEST(Planner, GivenStartUpRowsReplaceTheStartUpSteps) {
  // A run given its own rows q_1 … q_{s−1} as start_up reproduces itself bit for bit: the
  // given rows go in as the stepper's closed loop puts measured joints in.
  const Robot r = planar5();
  const Eigen::VectorXd q0 = Eigen::VectorXd::Constant(5, M_PI / 18);
  const double sigma = 0.01, h = 0.15;
  const Task task = tricuspid(r, q0, sigma);
  PlanOptions o = options("taylor", sigma, h);
  o.startup = taylorik::Startup::rk4;
  const auto first = taylorik::plan(r, task.p, task.pdot, q0, o);
  const taylorik::RowMatrix rows = first.q.middleRows(1, 4);
  const Eigen::Ref<const taylorik::RowMatrix> given(rows);
  const auto again = taylorik::plan(r, task.p, task.pdot, q0, o, {}, &given);
  EXPECT_EQ(again.q, first.q);
  EXPECT_EQ(again.error, first.error);
  // Other rows change the run from row 1 on, and a wrong shape is refused.
  taylorik::RowMatrix moved = rows;
  moved(0, 0) += 1e-6;
  const Eigen::Ref<const taylorik::RowMatrix> other(moved);
  EXPECT_NE(taylorik::plan(r, task.p, task.pdot, q0, o, {}, &other).q.row(5), first.q.row(5));
  const taylorik::RowMatrix three = rows.topRows(3);
  const Eigen::Ref<const taylorik::RowMatrix> short_rows(three);
  EXPECT_THROW(taylorik::plan(r, task.p, task.pdot, q0, o, {}, &short_rows), taylorik::InvalidArgument);
}

// Google Benchmark: kinematics (one-pass and KDL), the J⁺ solve and whole
// plans, for the planar arm, PUMA560 and UR5; and the hand-written PUMA loop.
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>

#include "handwritten_puma.hpp"
#include "small_cholesky.hpp"
#include "taylorik/taylorik.hpp"

using namespace taylorik;

namespace {

Robot arm(int which) {
  static const char* names[] = {"planar5", "puma560", "ur5"};
  return Robot::from_urdf_file(std::string(TAYLORIK_URDF_DIR) + "/" + names[which] + ".urdf", "base_link",
                               "tool0");
}

const char* arm_name(int which) {
  static const char* names[] = {"planar5", "puma560", "ur5"};
  return names[which];
}

// The astroid (a = 0.15 m) of the paper, anchored at the tip, task axes x, y, z
// (x, y for the planar arm), sampled at σ.
struct Task {
  RowMatrix p, pdot;
  Eigen::VectorXd q0;
  std::vector<int> axes;
};

Task task(const Robot& r, double sigma) {
  Task t;
  t.q0 = Eigen::VectorXd::Constant(r.dof(), r.dof() == 5 ? M_PI / 18 : 0.0);
  if (r.dof() == 6 && r.joint_names().size() == 6 && r.chain().getNrOfSegments() == 7 &&
      std::abs(r.pose(Eigen::VectorXd::Zero(6))(2, 3) - 0.4318) > 1e-9) {
    t.q0 << M_PI, -M_PI / 3, M_PI / 2, -2 * M_PI / 3, -M_PI / 2, 0;  // the UR5's start
  }
  t.axes = r.dof() == 5 ? std::vector<int>{0, 1} : std::vector<int>{0, 1, 2};
  const double T = 10, a = 0.15;
  const auto N = static_cast<Eigen::Index>(std::llround(T / sigma));
  const Eigen::Vector3d start = r.pose(t.q0).topRightCorner<3, 1>();
  const auto m = static_cast<Eigen::Index>(t.axes.size());
  t.p = RowMatrix::Zero(N + 1, m);
  t.pdot = RowMatrix::Zero(N + 1, m);
  for (Eigen::Index k = 0; k <= N; ++k) {
    const double tk = double(k) * sigma;
    const double phi = 2 * M_PI * std::pow(std::sin(M_PI * tk / (2 * T)), 2);
    const double dphi = M_PI * M_PI / T * std::sin(M_PI * tk / T);
    const double x = start(0) + a * std::pow(std::cos(phi), 3) - a;
    const double y = start(1) + a * std::pow(std::sin(phi), 3);
    t.p(k, 0) = x;
    t.p(k, 1) = y;
    t.pdot(k, 0) = -3 * a * std::pow(std::cos(phi), 2) * std::sin(phi) * dphi;
    t.pdot(k, 1) = 3 * a * std::pow(std::sin(phi), 2) * std::cos(phi) * dphi;
    if (m == 3) t.p(k, 2) = start(2);
  }
  return t;
}

void BM_Kinematics(benchmark::State& state) {
  const Robot r = arm(static_cast<int>(state.range(0)));
  Workspace kin(r, state.range(1) == 0 ? Backend::onepass : Backend::kdl);
  std::mt19937 gen(1);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  Eigen::VectorXd q(r.dof());
  for (int i = 0; i < r.dof(); ++i) q(i) = u(gen);
  for (auto _ : state) {
    kin.update(q.data());
    benchmark::DoNotOptimize(kin.jacobian().data());
    q(0) += 1e-9;
  }
  state.SetLabel(std::string(arm_name(state.range(0))) + (state.range(1) == 0 ? " one-pass" : " KDL") +
                 ", pose + Jacobian");
}
BENCHMARK(BM_Kinematics)->ArgsProduct({{0, 1, 2}, {0, 1}});

// The planner's own path: position rows of the Jacobian only, into a fixed buffer.
void BM_PositionKinematics(benchmark::State& state) {
  const Robot r = arm(static_cast<int>(state.range(0)));
  const FlatChain& flat = r.flat_chain();
  std::mt19937 gen(1);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  Eigen::VectorXd q(r.dof());
  for (int i = 0; i < r.dof(); ++i) q(i) = u(gen);
  Eigen::Vector3d p;
  Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, r.dof());
  for (auto _ : state) {
    flat.position_jacobian(q.data(), p, J.data());
    benchmark::DoNotOptimize(J.data());
    q(0) += 1e-9;
  }
  state.SetLabel(std::string(arm_name(state.range(0))) + " one-pass, position + position Jacobian");
}
BENCHMARK(BM_PositionKinematics)->DenseRange(0, 2);

// J⁺e = Jᵀ (JJᵀ)⁻¹ e for a 3×6 J: the planner's unrolled Cholesky (0) against
// Eigen's LLT (1) and LDLT (2).
void BM_PseudoInverseSolve(benchmark::State& state) {
  Eigen::Matrix<double, 3, 6> J = Eigen::Matrix<double, 3, 6>::Random();
  Eigen::Vector3d e = Eigen::Vector3d::Random();
  SmallCholesky<3> small;
  Eigen::LLT<Eigen::Matrix3d> llt;
  Eigen::LDLT<Eigen::Matrix3d> ldlt;
  for (auto _ : state) {
    const Eigen::Matrix3d A = J * J.transpose();
    Eigen::Matrix<double, 6, 1> dq;
    switch (state.range(0)) {
      case 0:
        small.compute(A);
        dq = J.transpose() * small.solve(e);
        break;
      case 1:
        llt.compute(A);
        dq = J.transpose() * llt.solve(e);
        break;
      default:
        ldlt.compute(A);
        dq = J.transpose() * ldlt.solve(e);
        break;
    }
    benchmark::DoNotOptimize(dq.data());
    e(0) += 1e-12;
  }
  static const char* names[] = {"taylorik SmallCholesky", "Eigen LLT", "Eigen LDLT"};
  state.SetLabel(names[state.range(0)]);
}
BENCHMARK(BM_PseudoInverseSolve)->DenseRange(0, 2);

void BM_Plan(benchmark::State& state) {
  const Robot r = arm(static_cast<int>(state.range(0)));
  const double sigma = 1e-4;
  const Task t = task(r, sigma);
  PlanOptions o;
  o.sigma = sigma;
  o.h = 0.2;
  o.task = std::make_shared<PositionTask>(t.axes.size() == 2 ? "xy" : "xyz");
  o.backend = state.range(1) == 0 ? Backend::onepass : Backend::kdl;
  for (auto _ : state) {
    PlanResult res = plan(r, t.p, t.pdot, t.q0, o);
    benchmark::DoNotOptimize(res.q.data());
  }
  state.SetItemsProcessed(state.iterations() * (t.p.rows() - 1));
  state.SetLabel(std::string(arm_name(state.range(0))) + (state.range(1) == 0 ? " one-pass" : " KDL") +
                 ", Taylor, sigma = 1e-4 (items = steps)");
}
BENCHMARK(BM_Plan)->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMillisecond);

void BM_HandwrittenPuma560(benchmark::State& state) {
  const Robot r = arm(1);
  const Task t = task(r, 1e-4);
  for (auto _ : state) {
    bench::HandwrittenResult res;  // fresh each run, as plan() allocates its result
    bench::handwritten_puma560_plan(t.p, t.pdot, bench::Vector6d::Zero(), 1e-4, 0.2, res);
    benchmark::DoNotOptimize(res.q.data());
  }
  state.SetItemsProcessed(state.iterations() * (t.p.rows() - 1));
  state.SetLabel("puma560 hand-written fixed-size loop (items = steps)");
}
BENCHMARK(BM_HandwrittenPuma560)->Unit(benchmark::kMillisecond);

}  // namespace

namespace {
void BM_HandwrittenPuma560Kinematics(benchmark::State& state) {
  bench::Vector6d q = bench::Vector6d::LinSpaced(6, 0.1, 0.6);
  Eigen::Vector3d p;
  Eigen::Matrix<double, 3, 6> J;
  for (auto _ : state) {
    bench::puma560_kinematics(q, p, J);
    benchmark::DoNotOptimize(J.data());
    q(0) += 1e-9;
  }
  state.SetLabel("puma560 hand-written position + position Jacobian");
}
BENCHMARK(BM_HandwrittenPuma560Kinematics);
}  // namespace

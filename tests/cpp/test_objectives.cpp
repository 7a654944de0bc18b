// Eq. 3's null-space objectives: the projection I − J⁺J keeps u off the task (in linear
// algebra and in the library's own step), each built-in objective's velocity is the
// descent direction of its potential (against central differences), and JointLimits keeps
// a tightened Panda inside its limits at every row of a plan.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "taylorik/objectives/joint_limits.hpp"
#include "taylorik/objectives/manipulability.hpp"
#include "taylorik/objectives/obstacles.hpp"
#include "taylorik/objectives/repetitive_motion.hpp"
#include "taylorik/plan.hpp"
#include "taylorik/stepper.hpp"
#include "taylorik/tasks/position.hpp"
#include "taylorik/workspace.hpp"

using taylorik::ObjectiveContext;
using taylorik::PlanOptions;
using taylorik::Robot;
using taylorik::RowMatrix;
namespace ob = taylorik::objectives;

namespace {

std::string urdf_path(const std::string& file) { return std::string(TAYLORIK_URDF_DIR) + "/" + file; }
Robot puma560() { return Robot::from_urdf_file(urdf_path("puma560.urdf"), "base_link", "tool0"); }
Robot panda() { return Robot::from_urdf_file(urdf_path("panda.urdf"), "panda_link0", "panda_link8"); }

// Franka's "ready" pose (taylorik.paper.experiments.PANDA_Q0).
Eigen::VectorXd panda_q0() {
  Eigen::VectorXd q(7);
  q << 0.0, -M_PI / 4, 0.0, -3 * M_PI / 4, 0.0, M_PI / 2, M_PI / 4;
  return q;
}

// Uniform in the joint limits, clipped to ±π.
Eigen::VectorXd random_q(const Robot& r, std::mt19937& gen) {
  Eigen::VectorXd q(r.dof());
  for (int i = 0; i < r.dof(); ++i) {
    std::uniform_real_distribution<double> d(std::max(r.lower()(i), -M_PI), std::min(r.upper()(i), M_PI));
    q(i) = d(gen);
  }
  return q;
}

Eigen::VectorXd random_vector(int n, std::mt19937& gen) {
  std::normal_distribution<double> d;
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = d(gen);
  return v;
}

// The linear (position) rows of the Jacobian, from a Workspace.
Eigen::MatrixXd linear_jacobian(const Robot& r, const Eigen::VectorXd& q) {
  taylorik::Workspace ws(r);
  ws.update(q.data(), false);
  return ws.linear();
}

// J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹.
Eigen::MatrixXd pinv(const Eigen::MatrixXd& J, double lambda = 0.0) {
  Eigen::MatrixXd A = J * J.transpose();
  A.diagonal().array() += lambda * lambda;
  return J.transpose() * A.ldlt().solve(Eigen::MatrixXd::Identity(J.rows(), J.rows()));
}

// u of one objective at q (t = 0), the run's q0 given.
Eigen::VectorXd velocity(const taylorik::Objective& obj, const Robot& r, const Eigen::VectorXd& q,
                         const Eigen::VectorXd& q0) {
  Eigen::VectorXd u = Eigen::VectorXd::Zero(r.dof());
  obj.add_velocity(ObjectiveContext{r, q.data(), q0.data(), 0.0}, u.data());
  return u;
}

// −∇Φ(q) by central differences of step `step`.
template <class Potential>
Eigen::VectorXd minus_gradient(const Potential& phi, const Eigen::VectorXd& q, double step) {
  Eigen::VectorXd g(q.size());
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    Eigen::VectorXd up = q, down = q;
    up(i) += step;
    down(i) -= step;
    g(i) = -(phi(up) - phi(down)) / (2 * step);
  }
  return g;
}

// The Panda circle of tests/python (r = 0.1 m in the base x-y plane, warp φ = 2π sin²(πt/2T),
// T = 10 s, anchored at the tip's start).
struct Samples {
  RowMatrix p, pdot;
};
Samples circle(const Robot& r, const Eigen::VectorXd& q0, double sigma, double radius = 0.1,
               double T = 10.0) {
  const auto N = static_cast<Eigen::Index>(std::llround(T / sigma));
  const Eigen::Vector3d start = r.pose(q0).topRightCorner<3, 1>();
  Samples s{RowMatrix(N + 1, 3), RowMatrix(N + 1, 3)};
  for (Eigen::Index k = 0; k <= N; ++k) {
    const double t = double(k) * sigma;
    const double phi = 2 * M_PI * std::pow(std::sin(M_PI * t / (2 * T)), 2);
    const double dphi = M_PI * M_PI / T * std::sin(M_PI * t / T);
    s.p.row(k) << start(0) + radius * (std::cos(phi) - 1), start(1) + radius * std::sin(phi), start(2);
    s.pdot.row(k) << -radius * std::sin(phi) * dphi, radius * std::cos(phi) * dphi, 0.0;
  }
  return s;
}

PlanOptions position_options(double sigma, double h,
                             std::vector<std::shared_ptr<const taylorik::Objective>> obj) {
  PlanOptions o;
  o.sigma = sigma;
  o.h = h;
  o.task = std::make_shared<taylorik::PositionTask>("xyz");
  o.objectives = std::move(obj);
  o.startup = taylorik::Startup::euler;  // single steps from q: Eq. 9 needs no next sample
  return o;
}

// ---- the null-space projection -------------------------------------------------------------

class ObjectiveProjection : public ::testing::TestWithParam<std::string> {
 protected:
  Robot robot() const { return GetParam() == "panda" ? panda() : puma560(); }
};

// J(I − J⁺J)u = (J − JJᵀ(JJᵀ)⁻¹J)u: zero up to the rounding of forming J⁺ (ε·|J||u| times
// up to the condition number of JJᵀ, ≤ 1e4 with the configurations kept; measured at most
// 7.3e-14·|J||u| over the 50 draws per arm).
TEST_P(ObjectiveProjection, NullSpacePartMovesNoTask) {
  const Robot r = robot();
  std::mt19937 gen(2026);
  int checked = 0;
  while (checked < 50) {
    const Eigen::VectorXd q = random_q(r, gen);
    const Eigen::MatrixXd J = linear_jacobian(r, q);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
    if (svd.singularValues().minCoeff() < 1e-2 * svd.singularValues().maxCoeff()) continue;  // near singular
    const Eigen::VectorXd u = random_vector(r.dof(), gen);
    const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(r.dof(), r.dof()) - pinv(J) * J;
    EXPECT_LE((J * P * u).norm(), 1e-12 * J.norm() * u.norm()) << "q = " << q.transpose();
    // and P is the orthogonal projector: P u ⟂ the task's rows, P P = P
    EXPECT_LE((P * P - P).norm(), 1e-12 * P.norm());
    ++checked;
  }
}

// The library's own step: one Euler start-up step (b = 1) from the same q, with and without a
// constant u (a Custom objective), differs by exactly σ(I − J⁺J)u, which moves no task row;
// with damping λ by σ(I − Jᵀ(JJᵀ + λ²I)⁻¹J)u, the matching damped projector.
TEST_P(ObjectiveProjection, TheStepAddsSigmaTimesTheProjectedU) {
  const Robot r = robot();
  std::mt19937 gen(7);
  const double sigma = 0.01;
  for (double lambda : {0.0, 0.05}) {
    int checked = 0;
    while (checked < 20) {
      const Eigen::VectorXd q = random_q(r, gen);
      const Eigen::MatrixXd J = linear_jacobian(r, q);
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
      if (svd.singularValues().minCoeff() < 1e-2 * svd.singularValues().maxCoeff()) continue;
      const Eigen::VectorXd u = random_vector(r.dof(), gen);
      auto constant = std::make_shared<ob::Custom>("constant u", [u](const double*, double, double* out) {
        for (Eigen::Index i = 0; i < u.size(); ++i) out[i] += u(i);
      });
      PlanOptions with = position_options(sigma, 0.2, {constant}), without = position_options(sigma, 0.2, {});
      with.damping = without.damping = lambda;
      taylorik::StepInput in;
      in.now.p = r.pose(q).topRightCorner<3, 1>() + Eigen::Vector3d(1e-3, -2e-3, 5e-4);  // some error
      in.now.pdot = random_vector(3, gen) * 0.1;
      taylorik::Stepper a(r, q, with), b(r, q, without);
      taylorik::StepOutput oa = a.make_output(), obo = b.make_output();
      ASSERT_EQ(a.step(in, oa), taylorik::Status::ok) << a.message();
      ASSERT_EQ(b.step(in, obo), taylorik::Status::ok) << b.message();
      const Eigen::VectorXd d = oa.q - obo.q;
      const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(r.dof(), r.dof()) - pinv(J, lambda) * J;
      // rounding: q ~ 1 rad carries ε absolute, so the difference of the two steps ~1e-15
      // against σ|u| ~ 3e-2, plus the two ways of forming P (measured at most 3.8e-14·σ|u|;
      // J d at most 1.3e-14·σ|J||u|; q̇ at most 1.1e-14·|u|)
      EXPECT_LE((d - sigma * P * u).norm(), 1e-12 * sigma * u.norm()) << "lambda = " << lambda;
      if (lambda == 0.0) EXPECT_LE((J * d).norm(), 1e-12 * sigma * J.norm() * u.norm());
      // the scheme's q̇ carries the same (I − J⁺J)u
      EXPECT_LE((oa.qdot - obo.qdot - P * u).norm(), 1e-12 * u.norm());
      ++checked;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(ObjectiveArms, ObjectiveProjection, ::testing::Values("puma560", "panda"),
                         [](const auto& info) { return info.param; });

// ---- each objective against its potential ------------------------------------------------

// u = −κ(q − q_home) = −∇(κ/2‖q − q_home‖²): the central difference of a quadratic is exact
// but for rounding (~ε·Φ/step ~ 1e-11 here), with q_home given and with the run's q0.
TEST(ObjectiveGradient, RepetitiveMotionDescendsItsQuadratic) {
  const Robot r = panda();
  std::mt19937 gen(11);
  const double kappa = 5.0;
  const Eigen::VectorXd q0 = panda_q0(), home = random_q(r, gen);
  for (const bool given : {true, false}) {
    const ob::RepetitiveMotion obj(kappa, given ? std::optional<Eigen::VectorXd>(home) : std::nullopt);
    const Eigen::VectorXd& target = given ? home : q0;
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::VectorXd q = random_q(r, gen);
      const auto phi = [&](const Eigen::VectorXd& x) { return 0.5 * kappa * (x - target).squaredNorm(); };
      const Eigen::VectorXd u = velocity(obj, r, q, q0);
      EXPECT_LE((u - minus_gradient(phi, q, 1e-4)).cwiseAbs().maxCoeff(), 1e-9);
      EXPECT_LE((u + kappa * (q - target)).cwiseAbs().maxCoeff(), 1e-15 * kappa * 10);
    }
  }
}

// u = gain ∇w (the library's central differences, step 1e-6) against a fourth-order central
// difference of value() at step 1e-3 (truncation ~h⁴·w⁽⁵⁾ ~ 1e-12, rounding ~ε·w/h ~ 1e-13):
// the library's own rounding dominates, ~ε/1e-6 times the rounding factor of √det(JJᵀ), which
// grows as 1/w towards a singularity (measured 8e-9 absolute at σ_min/σ_max = 1e-3). Kept:
// σ_min/σ_max > 0.01, where it is at most 5e-10·(|u| + gain); asserted 1e-8·(|u| + gain).
TEST(ObjectiveGradient, ManipulabilityAscendsItsValue) {
  for (const bool orientation : {false, true}) {
    for (const Robot& r : {panda(), puma560()}) {
      std::mt19937 gen(13);
      const double gain = 2.5;
      const ob::Manipulability obj(gain, orientation);
      for (int checked = 0; checked < 10;) {
        const Eigen::VectorXd q = random_q(r, gen);
        Eigen::JacobiSVD<Eigen::MatrixXd> svd(r.jacobian(q).topRows(orientation ? 6 : 3));
        if (svd.singularValues().minCoeff() < 0.01 * svd.singularValues().maxCoeff()) continue;
        ++checked;
        const Eigen::VectorXd u = velocity(obj, r, q, q);
        Eigen::VectorXd want(r.dof());
        const double h = 1e-3;
        for (int i = 0; i < r.dof(); ++i) {
          auto w = [&](double dq) {
            Eigen::VectorXd x = q;
            x(i) += dq;
            return obj.value(r, x.data());
          };
          want(i) = gain * (8 * (w(h) - w(-h)) - (w(2 * h) - w(-2 * h))) / (12 * h);
        }
        EXPECT_LE((u - want).cwiseAbs().maxCoeff(), 1e-8 * (u.norm() + gain))
            << r.dof() << " joints, orientation " << orientation << ", q = " << q.transpose();
      }
    }
  }
}

// JointLimits' push u_i = gain·margin·(ramp(below) − ramp(above)), ramp(x) = x³ (x > 0),
// below = (lo + m − q)/m: the descent of Φ = gain·m²/4·Σ(ramp4(below) + ramp4(above)).
TEST(ObjectiveGradient, JointLimitsPushDescendsItsPotential) {
  const Robot r = panda();
  const double margin = 0.2, gain = 20.0;
  const ob::JointLimits obj(margin, gain);
  const auto quartic = [](double x) { return x > 0 ? x * x * x * x : 0.0; };
  const auto phi = [&](const Eigen::VectorXd& q) {
    double s = 0;
    for (int i = 0; i < r.dof(); ++i) {
      s += quartic((r.lower()(i) + margin - q(i)) / margin) +
           quartic((q(i) - (r.upper()(i) - margin)) / margin);
    }
    return gain * margin * margin / 4 * s;
  };
  // every joint inside its margin, alternately near the lower and the upper limit
  Eigen::VectorXd q(r.dof());
  for (int i = 0; i < r.dof(); ++i) q(i) = i % 2 ? r.lower()(i) + 0.07 * (i + 1) / 7 : r.upper()(i) - 0.05;
  const Eigen::VectorXd u = velocity(obj, r, q, q);
  // step 1e-6 on Φ ~ 0.1: rounding ~ε·Φ/1e-6 ~ 1e-11 (measured 1.2e-10·max|u|)
  EXPECT_LE((u - minus_gradient(phi, q, 1e-6)).cwiseAbs().maxCoeff(), 1e-7 * u.cwiseAbs().maxCoeff());
  for (int i = 0; i < r.dof(); ++i) EXPECT_EQ(u(i) > 0, i % 2 == 1) << "joint " << i << " pushed inward";
  // outside the margins: no push at all
  EXPECT_TRUE(velocity(obj, r, panda_q0(), panda_q0()).isZero(0.0));
}

// Obstacles: a sphere beside the middle of the Panda's elbow segment (link4 -> link5 origins),
// within the push's band (margin m to m + influence I) of that segment only. The clearance
// c(q) is then that segment's, and u = w(c)·Jₓᵀn, w = gain·x³/(1 − x), x = (m + I − c)/I,
// with n the unit vector from the centre to the closest point x and Jₓ the Jacobian of x as a
// point of the link: u = −∇Φ(q), Φ = gain·I·(−x³/3 − x²/2 − x − ln(1 − x)) (dΦ/dc = −w).
TEST(ObjectiveGradient, ObstacleRepulsionDescendsItsPotential) {
  const Robot r = panda();
  std::mt19937 gen(17);
  const double margin = 0.01, influence = 0.1, gain = 3.0, radius = 0.05;
  int checked = 0;
  for (int trial = 0; trial < 200 && checked < 10; ++trial) {
    // a q near the ready pose, and a sphere 0.02-0.08 m clear of the segment's middle
    const Eigen::VectorXd q = panda_q0() + 0.3 * random_vector(7, gen);
    if ((q.array() < r.lower().array()).any() || (q.array() > r.upper().array()).any()) continue;
    const auto L = r.link_positions(q);
    const int seg = 4;  // points 4 and 5: the origins of link4 and link5
    const Eigen::Vector3d a = L.row(seg).transpose(), b = L.row(seg + 1).transpose();
    const Eigen::Vector3d mid = 0.5 * (a + b), axis = (b - a).normalized();
    Eigen::Vector3d side = random_vector(3, gen);
    side = (side - side.dot(axis) * axis).normalized();
    std::uniform_real_distribution<double> gap(0.02, 0.08);
    const double g = gap(gen);
    const Eigen::Vector3d centre = mid + (radius + g) * side;
    const ob::Obstacles obj(std::vector<ob::Sphere>{ob::Sphere{centre, radius}}, margin, gain, 0.0,
                            influence);
    // only this segment within the margin (every other segment of the stick figure farther)
    bool alone = true;
    for (int i = 0; i + 1 < L.rows(); ++i) {
      if (i == seg) continue;
      const Eigen::Vector3d p = L.row(i).transpose(), d = L.row(i + 1).transpose() - p;
      const double s =
          d.squaredNorm() > 0 ? std::clamp((centre - p).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
      alone = alone && (p + s * d - centre).norm() - radius > margin + influence + 0.01;
    }
    if (!alone) continue;
    // the model's segments are the link origins' stick figure: its clearance is ours
    ASSERT_NEAR(obj.clearance(r, q.data()), g, 1e-12);
    const auto clearance = [&](const Eigen::VectorXd& x) { return obj.clearance(r, x.data()); };
    const auto phi = [&](const Eigen::VectorXd& q_) {
      const double x = (margin + influence - clearance(q_)) / influence;
      return gain * influence * (-x * x * x / 3 - x * x / 2 - x - std::log(1 - x));
    };
    const Eigen::VectorXd u = velocity(obj, r, q, q);
    ASSERT_GT(u.norm(), 0.0);
    // central differences of step 1e-6 rad on c ~ 0.05 m: rounding ~ε·c/1e-6 ~ 1e-10·|u|
    // (the differences seen are rounding-sized, far below the bound)
    EXPECT_LE((u - minus_gradient(phi, q, 1e-6)).norm(), 1e-6 * u.norm()) << "q = " << q.transpose();
    // u = gain·ramp·Jₓᵀn, Jₓ of the material point x = a + s(b − a) (s held) by differences
    const double s = (centre - a).dot(b - a) / (b - a).squaredNorm();
    const Eigen::Vector3d x = a + s * (b - a), n = (x - centre).normalized();
    Eigen::MatrixXd Jx(3, 7);
    for (int j = 0; j < 7; ++j) {
      Eigen::VectorXd up = q, down = q;
      up(j) += 1e-6;
      down(j) -= 1e-6;
      const auto Lu = r.link_positions(up), Ld = r.link_positions(down);
      const Eigen::Vector3d xu = Lu.row(seg).transpose() + s * (Lu.row(seg + 1) - Lu.row(seg)).transpose();
      const Eigen::Vector3d xd = Ld.row(seg).transpose() + s * (Ld.row(seg + 1) - Ld.row(seg)).transpose();
      Jx.col(j) = (xu - xd) / 2e-6;
    }
    const double xg = (margin + influence - g) / influence;
    const Eigen::VectorXd expected = gain * std::pow(xg, 3) / (1 - xg) * Jx.transpose() * n;
    EXPECT_LE((u - expected).norm(), 1e-6 * u.norm());
    // the direction: a small step along u increases the clearance (by ~|u|·ε to first order)
    const double eps = 1e-4;
    EXPECT_GT(clearance(q + eps * u / u.norm()), g + 0.5 * eps * (Jx.transpose() * n).dot(u) / u.norm());
    ++checked;
  }
  EXPECT_EQ(checked, 10) << "too few configurations with the sphere beside one segment only";
}

// ---- JointLimits in a plan ------------------------------------------------------------------

std::string read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The Panda with panda_joint2's lower limit replaced.
Robot tightened_panda(double lower) {
  std::string xml = read(urdf_path("panda.urdf"));
  const auto joint = xml.find("<joint name=\"panda_joint2\"");
  const auto at = xml.find("lower=\"", joint) + 7;
  const auto end = xml.find('"', at);
  std::ostringstream v;
  v.precision(17);
  v << lower;
  xml.replace(at, end - at, v.str());
  return Robot::from_urdf_string(xml, "panda_link0", "panda_link8");
}

TEST(ObjectivePlan, JointLimitsKeepATightenedPandaInside) {
  const Robot r = panda();
  const Eigen::VectorXd q0 = panda_q0();
  const double sigma = 0.01;
  const Samples s = circle(r, q0, sigma);
  PlanOptions o = position_options(sigma, 0.2, {});
  o.startup = taylorik::Startup::rk4;
  const auto free = taylorik::plan(r, s.p, s.pdot, q0, o);
  // the u = 0 run takes joint 2 0.638 rad below q0 (tests/python measured the same)
  const double excursion = q0(1) - free.q.col(1).minCoeff();
  ASSERT_GT(excursion, 0.3);
  const Robot tight = tightened_panda(q0(1) - excursion / 2);
  ASSERT_DOUBLE_EQ(tight.lower()(1), q0(1) - excursion / 2);
  const auto crossed = taylorik::plan(tight, s.p, s.pdot, q0, o);
  ASSERT_LT(crossed.q.col(1).minCoeff(), tight.lower()(1));  // without the objective: crossed
  for (const double margin : {0.2, 0.0}) {                   // the push and saturation; saturation alone
    o.objectives = {std::make_shared<ob::JointLimits>(margin, 20.0)};
    const auto res = taylorik::plan(tight, s.p, s.pdot, q0, o);
    for (Eigen::Index k = 0; k < res.q.rows(); ++k) {
      for (int i = 0; i < tight.dof(); ++i) {
        ASSERT_GE(res.q(k, i), tight.lower()(i)) << "row " << k << ", joint " << i << ", margin " << margin;
        ASSERT_LE(res.q(k, i), tight.upper()(i)) << "row " << k << ", joint " << i << ", margin " << margin;
      }
    }
    // the task held all the same (measured 1.99e-8 m with the push, 1.72e-6 m by saturation alone)
    EXPECT_LT(res.error.rowwise().norm().maxCoeff(), margin > 0 ? 1e-7 : 1e-5);
  }
}

// planar5 (links 1 m) with every joint caged to q0 ± 0.05 rad on the tricuspid (a = 0.5 m) of
// tests/cpp/test_planner.cpp: saturation runs out of joints and the 2-row task cannot be held.
Robot caged_planar5(const Eigen::VectorXd& q0) {
  std::string xml = read(urdf_path("planar5.urdf"));
  std::size_t at = 0;
  for (int i = 0; i < 5; ++i) {
    at = xml.find("<limit lower=\"", at);
    const auto end = xml.find("effort=", at);
    std::ostringstream v;
    v.precision(17);
    v << "<limit lower=\"" << q0(i) - 0.05 << "\" upper=\"" << q0(i) + 0.05 << "\" ";
    xml.replace(at, end - at, v.str());
    at += v.str().size();
  }
  return Robot::from_urdf_string(xml, "base_link", "tool0");
}

Samples tricuspid(const Robot& r, const Eigen::VectorXd& q0, double sigma, double T = 10.0) {
  const double a = 0.5;
  const auto N = static_cast<Eigen::Index>(std::llround(T / sigma));
  const Eigen::Vector3d start = r.pose(q0).topRightCorner<3, 1>();
  Samples s{RowMatrix(N + 1, 2), RowMatrix(N + 1, 2)};
  for (Eigen::Index k = 0; k <= N; ++k) {
    const double t = double(k) * sigma;
    const double phi = 2 * M_PI * std::pow(std::sin(M_PI * t / (2 * T)), 2);
    const double dphi = M_PI * M_PI / T * std::sin(M_PI * t / T);
    s.p.row(k) << start(0) + a * (2 * std::cos(phi) + std::cos(2 * phi)) - 3 * a,
        start(1) + a * (2 * std::sin(phi) - std::sin(2 * phi));
    s.pdot.row(k) << a * (-2 * std::sin(phi) - 2 * std::sin(2 * phi)) * dphi,
        a * (2 * std::cos(phi) - 2 * std::cos(2 * phi)) * dphi;
  }
  return s;
}

// LIBRARY BUG (the damped cases fail): JointLimits(infeasible = stop) must stop when the task
// cannot be held with the unsaturated joints, damped or not. saturate() (cpp/src/stepper.cpp)
// judges the rank of J W by det(J W Jᵀ + λ²I) > 1e-12·(trace/M)^M with λ²I already added:
// λ²I alone passes, so with damping > 0 the run never stops and silently gives up the task
// (measured: it completes with a maximum error of 2.5 m; undamped it stops at step 88).
TEST(ObjectivePlan, InfeasibleLimitsStopAlsoWhenDamped) {
  const Eigen::VectorXd q0 = Eigen::VectorXd::Constant(5, M_PI / 18);
  const Robot r = caged_planar5(q0);
  ASSERT_NEAR(r.upper()(3) - r.lower()(3), 0.1, 1e-12);
  const Samples s = tricuspid(r, q0, 0.01);
  for (const double damping : {0.0, 1e-3, 1e-2}) {
    PlanOptions o = position_options(0.01, 0.15, {std::make_shared<ob::JointLimits>()});
    o.task = std::make_shared<taylorik::PositionTask>("xy");
    o.damping = damping;
    o.max_error_growth = 10.0;  // so that only the limits can stop the run
    bool stopped = false;
    double max_error = 0.0;
    try {
      max_error = taylorik::plan(r, s.p, s.pdot, q0, o).error.rowwise().norm().maxCoeff();
    } catch (const taylorik::JointLimitError& e) {
      stopped = true;
      EXPECT_NE(std::string(e.what()).find("reaches its limit"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(stopped) << "damping " << damping << ": the run completed, max error " << max_error << " m";
  }
}

}  // namespace

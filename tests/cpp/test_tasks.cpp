// One conformance tester that every built-in task goes through (in the manner
// of manif's per-group tester): for each (arm, task) pair, the Jacobian J is
// checked against central differences of e(q), the rate v against −∂e/∂t, e
// against zero at the tool's own pose, and the descriptive methods against
// what task.hpp, tasks/position.hpp and tasks/pose.hpp say. Then the bad
// arguments the constructors and Stepper/plan must refuse.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "taylorik/plan.hpp"
#include "taylorik/stepper.hpp"
#include "taylorik/tasks/pose.hpp"
#include "taylorik/tasks/position.hpp"
#include "taylorik/workspace.hpp"

using taylorik::InvalidArgument;
using taylorik::PlanOptions;
using taylorik::PoseTask;
using taylorik::PositionTask;
using taylorik::Reference;
using taylorik::Robot;
using taylorik::RowMatrix;
using taylorik::Task;
using taylorik::Workspace;

namespace {

struct Arm {
  const char* name;
  const char* file;
  const char* base;
  const char* tip;
};

const Arm kPuma560{"puma560", "puma560.urdf", "base_link", "tool0"};
const Arm kPanda{"panda", "panda.urdf", "panda_link0", "panda_link8"};

Robot load(const Arm& arm) {
  return Robot::from_urdf_file(std::string(TAYLORIK_URDF_DIR) + "/" + arm.file, arm.base, arm.tip);
}

// One task on one arm, with what the headers promise about it written out
// here (not read back from the task).
struct TaskCase {
  Arm arm;
  bool pose;        // PoseTask, else PositionTask
  std::string arg;  // PositionTask's axes, PoseTask's free axis ("" = full pose)
  // expected, from the headers
  int rows;
  int position_rows;
  std::vector<int> position_axes;
  bool needs_rotation;
  std::string name;

  std::shared_ptr<const Task> make() const {
    if (pose) return std::make_shared<PoseTask>(arg);
    return std::make_shared<PositionTask>(arg);
  }
  // e.g. panda_PoseTask_free_z, puma560_PositionTask_xz, panda_PoseTask_full
  std::string label() const {
    return std::string(arm.name) + (pose ? "_PoseTask_" + (arg.empty() ? std::string("full") : "free_" + arg)
                                         : "_PositionTask_" + arg);
  }
};

std::vector<TaskCase> cases() {
  std::vector<TaskCase> out;
  for (const Arm& arm : {kPuma560, kPanda}) {
    out.push_back({arm, false, "xyz", 3, 3, {0, 1, 2}, false, "PositionTask('xyz')"});
    out.push_back({arm, false, "xz", 2, 2, {0, 2}, false, "PositionTask('xz')"});
    out.push_back({arm, false, "y", 1, 1, {1}, false, "PositionTask('y')"});
    // PoseTask's name is the Python constructor's spelling (PoseTask(free_axis='x')),
    // in the form of task.hpp's example "PositionTask('xyz')".
    out.push_back({arm, true, "", 6, 3, {0, 1, 2}, true, "PoseTask()"});
    out.push_back({arm, true, "x", 5, 3, {0, 1, 2}, true, "PoseTask(free_axis='x')"});
    out.push_back({arm, true, "y", 5, 3, {0, 1, 2}, true, "PoseTask(free_axis='y')"});
    out.push_back({arm, true, "z", 5, 3, {0, 1, 2}, true, "PoseTask(free_axis='z')"});
  }
  return out;
}

void PrintTo(const TaskCase& c, std::ostream* os) { *os << c.name << " on " << c.arm.name; }

// The task's outputs at one q and one reference.
struct Eval {
  Eigen::VectorXd e, v;
  Eigen::MatrixXd J;  // m×n, column-major with leading dimension m, as evaluate() writes it
};

// The Workspace is updated the way the Stepper updates it (rotation only if the task needs it).
Eval evaluate(const Task& task, Workspace& ws, const Eigen::VectorXd& q, const Reference& ref) {
  ws.update(q.data(), task.needs_rotation());
  Eval r{Eigen::VectorXd(task.rows()), Eigen::VectorXd(task.rows()),
         Eigen::MatrixXd(task.rows(), ws.robot().dof())};
  task.evaluate(ws, ref, r.e.data(), r.v.data(), r.J.data());
  return r;
}

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& phi) {
  const double t = phi.norm();
  return t == 0.0 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(t, phi / t).toRotationMatrix();
}

Eigen::Vector3d random_unit(std::mt19937& gen) {
  std::normal_distribution<double> g;
  Eigen::Vector3d a(g(gen), g(gen), g(gen));
  return a.normalized();
}

// Uniform within the URDF's limits (both arms have finite ones), kept 0.01 rad
// inside so that q ± ε stays within them.
Eigen::VectorXd random_q(const Robot& r, std::mt19937& gen) {
  Eigen::VectorXd q(r.dof());
  for (int i = 0; i < r.dof(); ++i) {
    q(i) = std::uniform_real_distribution<double>(r.lower()(i) + 0.01, r.upper()(i) - 0.01)(gen);
  }
  return q;
}

// A reference near the tool at q: position and rotation taken at a nearby q
// (each joint moved by up to 0.1 rad), the rotation turned further by a random
// rotation of up to 1 rad, and random rates (|ṗ_i| ≤ 1 m/s, |ω_i| ≤ 1 rad/s).
// Only the first position_rows() entries of p and ṗ are meaningful.
Reference nearby_reference(const Task& task, const Robot& r, const Eigen::VectorXd& q, std::mt19937& gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd qn = q;
  for (int i = 0; i < r.dof(); ++i) qn(i) += 0.1 * u(gen);
  const Eigen::Matrix4d T = r.pose(qn);
  Reference ref;
  const std::vector<int> axes = task.position_axes();
  for (int i = 0; i < task.position_rows(); ++i) {
    ref.p(i) = T(axes[i], 3) + 0.01 * u(gen);
    ref.pdot(i) = u(gen);
  }
  const double angle = std::uniform_real_distribution<double>(0.0, 1.0)(gen);
  ref.R = exp_so3(angle * random_unit(gen)) * T.topLeftCorner<3, 3>();
  ref.omega << u(gen), u(gen), u(gen);
  return ref;
}

// The full pose's hard case: R_d = exp(−φ) R(q) with |φ| = π − 1e-3, so that
// R(q) R_dᵀ = exp(φ) and e_R = φ, an angle 1e-3 short of the log's cut at π.
Reference near_pi_reference(const Robot& r, const Eigen::VectorXd& q, const Eigen::Vector3d& phi,
                            std::mt19937& gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Matrix4d T = r.pose(q);
  Reference ref;
  for (int i = 0; i < 3; ++i) {
    ref.p(i) = T(i, 3) + 0.01 * u(gen);
    ref.pdot(i) = u(gen);
  }
  ref.R = exp_so3(-phi) * T.topLeftCorner<3, 3>();
  ref.omega << u(gen), u(gen), u(gen);
  return ref;
}

// Finite-difference tolerance, for ε = 1e-6 and central differences:
//  - truncation: ε²/6·|e'''| with |e'''| ≤ ~10 (m or rad per rad³: the arms
//    reach ~1 m; the SO(3) log and its left Jacobian stay analytic up to
//    2π, so near π too), i.e. ≤ ~2e-12;
//  - rounding: e carries an absolute error of a few tens of ulps of its
//    inputs' size (~π for the orientation rows, ~1 m for the position rows,
//    through ~8 frame products and the log), δe ≲ 30·1.1e-16·3 ≈ 1e-14, which
//    the difference quotient turns into ≲ δe/ε ≈ 1e-8.
// So 1e-8 bounds both, and a wrong entry (errors of order 0.01–1) shows.
constexpr double kEps = 1e-6;
constexpr double kFdTol = 1e-8;

class TaskConformance : public ::testing::TestWithParam<TaskCase> {
 protected:
  void SetUp() override {
    robot_ = std::make_unique<Robot>(load(GetParam().arm));
    task_ = GetParam().make();
  }
  // The references a case is checked at: 20 random (q, nearby reference), and for
  // every orientation task 3 with e_R near π (φ along random axes).
  std::vector<std::pair<Eigen::VectorXd, Reference>> samples(unsigned seed) const {
    std::mt19937 gen(seed);
    std::vector<std::pair<Eigen::VectorXd, Reference>> out;
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd q = random_q(*robot_, gen);
      out.emplace_back(q, nearby_reference(*task_, *robot_, q, gen));
    }
    if (task_->needs_rotation()) {
      for (int trial = 0; trial < 3; ++trial) {
        const Eigen::VectorXd q = random_q(*robot_, gen);
        out.emplace_back(q, near_pi_reference(*robot_, q, (M_PI - 1e-3) * random_unit(gen), gen));
      }
    }
    return out;
  }
  std::unique_ptr<Robot> robot_;
  std::shared_ptr<const Task> task_;
};

}  // namespace

TEST_P(TaskConformance, DescribesItselfAsTheHeadersSay) {
  const TaskCase& c = GetParam();
  EXPECT_EQ(task_->rows(), c.rows);
  EXPECT_EQ(task_->position_rows(), c.position_rows);
  EXPECT_EQ(task_->position_axes(), c.position_axes);
  EXPECT_EQ(task_->needs_rotation(), c.needs_rotation);
  EXPECT_EQ(task_->name(), c.name);
  EXPECT_GE(task_->rows(), 1);
  EXPECT_LE(task_->rows(), taylorik::kMaxTaskRows);
  EXPECT_LE(task_->position_rows(), task_->rows());  // the position rows lead
  EXPECT_EQ(static_cast<int>(task_->position_axes().size()), task_->position_rows());
  if (c.pose) {
    const auto& pose = dynamic_cast<const PoseTask&>(*task_);
    EXPECT_EQ(pose.free_axis(), c.arg.empty() ? -1 : c.arg[0] - 'x');
  } else {
    EXPECT_EQ(dynamic_cast<const PositionTask&>(*task_).axes(), c.position_axes);
  }
}

TEST_P(TaskConformance, ErrorIsZeroAtTheToolsOwnPose) {
  const int m = task_->rows(), p = task_->position_rows();
  Workspace ws(*robot_);
  std::mt19937 gen(3);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_q(*robot_, gen);
    ws.update(q.data(), task_->needs_rotation());  // as evaluate() below will
    Reference ref;
    // What a task does not read is poisoned: the entries of p and ṗ past the
    // position rows, and for a position task the orientation (task.hpp: the
    // first position_rows() entries are used; R_d and ω_d for orientation tasks only).
    ref.p.setConstant(nan);
    ref.pdot.setConstant(nan);
    const std::vector<int> axes = task_->position_axes();
    for (int i = 0; i < p; ++i) {
      ref.p(i) = ws.position()(axes[i]);
      ref.pdot(i) = 0.0;
    }
    if (task_->needs_rotation()) {
      ref.R = ws.rotation();
      ref.omega.setZero();
    } else {
      ref.R.setConstant(nan);
      ref.omega.setConstant(nan);
    }
    const Eval r = evaluate(*task_, ws, q, ref);
    ASSERT_TRUE(r.e.allFinite() && r.v.allFinite() && r.J.allFinite())
        << "a task read an entry it should not, at q = " << q.transpose() << "\ne = " << r.e.transpose();
    // f(q) − f(q) of the same doubles (the Workspace is updated at the same q
    // the same way): exactly zero.
    for (int i = 0; i < p; ++i) EXPECT_EQ(r.e(i), 0.0) << "row " << i << " at q = " << q.transpose();
    // Orientation rows: log(R Rᵀ), or the dot products of R's columns: zero up to
    // R's departure from orthonormality, a few ulps per frame product (~8 of
    // them): ≲ 8·4·1.1e-16 ≈ 4e-15, so 1e-14.
    for (int i = p; i < m; ++i) {
      EXPECT_LE(std::abs(r.e(i)), 1e-14) << "row " << i << " at q = " << q.transpose();
      worst = std::max(worst, std::abs(r.e(i)));
    }
    // v = −∂e/∂t is zero for a reference at rest
    EXPECT_EQ(r.v.cwiseAbs().maxCoeff(), 0.0);
  }
  std::printf("[ info     ] %s: largest orientation error at the own pose %.3g\n", task_->name().c_str(),
              worst);
}

TEST_P(TaskConformance, JacobianMatchesCentralDifferencesOfTheError) {
  const int m = task_->rows(), n = robot_->dof();
  Workspace ws(*robot_);
  double worst = 0.0;
  for (const auto& [q, ref] : samples(11)) {
    const Eval at = evaluate(*task_, ws, q, ref);
    Eigen::MatrixXd Jfd(m, n);
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd qp = q, qm = q;
      qp(j) += kEps;
      qm(j) -= kEps;
      Jfd.col(j) = (evaluate(*task_, ws, qp, ref).e - evaluate(*task_, ws, qm, ref).e) / (2 * kEps);
    }
    const double diff = (at.J - Jfd).cwiseAbs().maxCoeff();
    worst = std::max(worst, diff);
    EXPECT_LE(diff, kFdTol) << "at q = " << q.transpose() << "\ne = " << at.e.transpose() << "\nJ =\n"
                            << at.J << "\ncentral differences =\n"
                            << Jfd;
  }
  std::printf("[ info     ] %s on %s: largest |J - FD| %.3g\n", task_->name().c_str(), GetParam().arm.name,
              worst);
}

TEST_P(TaskConformance, RateIsMinusTheTimeDerivativeOfTheError) {
  // p_d(t) = p0 + t ṗ, R_d(t) = exp(t[ω]×) R0 (so Ṙ_d = [ω]× R_d): v at t = 0
  // must be −∂e/∂t at fixed q, here by central differences in t with τ = ε
  // (same argument as for J: the position rows are linear in t, the
  // orientation rows analytic with |∂³e/∂t³| ≲ |ω|³ ≤ ~5).
  Workspace ws(*robot_);
  double worst = 0.0;
  for (const auto& [q, ref0] : samples(13)) {
    auto at_time = [&, &ref0 = ref0](double t) {
      Reference r = ref0;
      r.p = ref0.p + t * ref0.pdot;
      r.R = exp_so3(t * ref0.omega) * ref0.R;
      return r;
    };
    const Eval at = evaluate(*task_, ws, q, ref0);
    const Eigen::VectorXd dedt =
        (evaluate(*task_, ws, q, at_time(kEps)).e - evaluate(*task_, ws, q, at_time(-kEps)).e) / (2 * kEps);
    const double diff = (at.v + dedt).cwiseAbs().maxCoeff();
    worst = std::max(worst, diff);
    EXPECT_LE(diff, kFdTol) << "at q = " << q.transpose() << "\nv = " << at.v.transpose()
                            << "\n-de/dt = " << (-dedt).transpose();
  }
  std::printf("[ info     ] %s on %s: largest |v + de/dt| %.3g\n", task_->name().c_str(), GetParam().arm.name,
              worst);
}

INSTANTIATE_TEST_SUITE_P(Builtin, TaskConformance, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<TaskCase>& info) { return info.param.label(); });

// ---- what only some tasks have ----

TEST(PoseTaskFull, LogIsTheRotationVectorNearPi) {
  // The full pose's e_R at R R_dᵀ = exp(φ), |φ| = π − 1e-3: e_R = φ. The log's
  // sensitivity to R is |J_l⁻¹| ≈ 1.6 there, and R R_dᵀ carries ~1e-15 of
  // rounding, so 1e-13 holds, and a log that loses digits near π (the trace
  // formula's acos loses half of them: ~1e-8) fails.
  const PoseTask task;
  for (const Arm& arm : {kPuma560, kPanda}) {
    const Robot r = load(arm);
    std::mt19937 gen(17);
    Workspace ws(r);
    double worst = 0.0;
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd q = random_q(r, gen);
      const Eigen::Vector3d phi = (M_PI - 1e-3) * random_unit(gen);
      const Eval at = evaluate(task, ws, q, near_pi_reference(r, q, phi, gen));
      const double diff = (at.e.tail<3>() - phi).cwiseAbs().maxCoeff();
      worst = std::max(worst, diff);
      EXPECT_LE(diff, 1e-13) << arm.name << ": e_R = " << at.e.tail<3>().transpose()
                             << ", phi = " << phi.transpose();
    }
    std::printf("[ info     ] %s: largest |e_R - phi| near pi %.3g\n", arm.name, worst);
  }
}

TEST(PositionTaskUpdates, PositionOnlyAndFullUpdatesAgree) {
  // A position task reads only the linear rows, which a position-only update
  // computes by another routine: the two give the same e, v and J to rounding
  // (a few ulps of ~1 m and ~1 m/rad: 1e-15).
  for (const TaskCase& c : cases()) {
    if (c.pose) continue;
    const Robot r = load(c.arm);
    const std::shared_ptr<const Task> task = c.make();
    std::mt19937 gen(19);
    Workspace lean_ws(r), full_ws(r);
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd q = random_q(r, gen);
      const Reference ref = nearby_reference(*task, r, q, gen);
      const Eval lean = evaluate(*task, lean_ws, q, ref);  // update(q, false)
      full_ws.update(q.data(), true);
      Eval full{Eigen::VectorXd(task->rows()), Eigen::VectorXd(task->rows()),
                Eigen::MatrixXd(task->rows(), r.dof())};
      task->evaluate(full_ws, ref, full.e.data(), full.v.data(), full.J.data());
      EXPECT_LE((lean.e - full.e).cwiseAbs().maxCoeff(), 1e-15) << c.label();
      EXPECT_EQ(lean.v, full.v) << c.label();
      EXPECT_LE((lean.J - full.J).cwiseAbs().maxCoeff(), 1e-15) << c.label();
    }
  }
}

// ---- arguments the constructors refuse ----

namespace {

// Runs make(), which must throw InvalidArgument whose message names `parameter`.
template <class F>
void expect_invalid(F make, const std::string& parameter, const std::string& what) {
  try {
    make();
    ADD_FAILURE() << what << " was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(parameter), std::string::npos)
        << what << ": the message does not name " << parameter << ": " << e.what();
  }
}

}  // namespace

TEST(TaskArguments, BadAxesAndFreeAxesAreRefusedNamingTheParameter) {
  expect_invalid([] { PoseTask("w"); }, "free_axis", "PoseTask(\"w\")");
  expect_invalid([] { PoseTask("xy"); }, "free_axis", "PoseTask(\"xy\")");
  expect_invalid([] { PoseTask("X"); }, "free_axis", "PoseTask(\"X\")");
  expect_invalid([] { PositionTask("xx"); }, "axes", "PositionTask(\"xx\")");
  expect_invalid([] { PositionTask(""); }, "axes", "PositionTask(\"\")");
  expect_invalid([] { PositionTask("xq"); }, "axes", "PositionTask(\"xq\")");
  expect_invalid([] { PositionTask("xyzx"); }, "axes", "PositionTask(\"xyzx\")");
  // and the good ones are accepted
  EXPECT_NO_THROW(PositionTask("zyx"));
  EXPECT_NO_THROW(PoseTask(""));
}

TEST(TaskArguments, MoreRowsThanJointsIsRefusedByStepperAndPlan) {
  // PoseTask() has 6 rows; the planar arm has 5 joints.
  const Robot r =
      Robot::from_urdf_file(std::string(TAYLORIK_URDF_DIR) + "/planar5.urdf", "base_link", "tool0");
  ASSERT_EQ(r.dof(), 5);
  const Eigen::VectorXd q0 = Eigen::VectorXd::Constant(5, M_PI / 18);
  PlanOptions o;
  o.task = std::make_shared<PoseTask>();
  auto expect_clear = [](const InvalidArgument& e) {
    const std::string msg = e.what();
    // names the task, its rows and the arm's joints
    EXPECT_NE(msg.find("PoseTask()"), std::string::npos) << msg;
    EXPECT_NE(msg.find("6 rows"), std::string::npos) << msg;
    EXPECT_NE(msg.find("5 joints"), std::string::npos) << msg;
  };
  try {
    taylorik::Stepper s(r, q0, o);
    ADD_FAILURE() << "Stepper accepted a 6-row task on a 5-joint arm";
  } catch (const InvalidArgument& e) {
    expect_clear(e);
  }
  // plan() with well-formed samples otherwise (the tip held at its start)
  const Eigen::Matrix4d T = r.pose(q0);
  const Eigen::Index rows = 11;
  RowMatrix p(rows, 3), pdot = RowMatrix::Zero(rows, 3), R(rows, 9), omega = RowMatrix::Zero(rows, 3);
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Rrow = T.topLeftCorner<3, 3>();
  for (Eigen::Index k = 0; k < rows; ++k) {
    p.row(k) = T.topRightCorner<3, 1>().transpose();
    R.row(k) = Eigen::Map<const Eigen::Matrix<double, 1, 9>>(Rrow.data());
  }
  try {
    taylorik::plan(r, p, pdot, R, omega, q0, o);
    ADD_FAILURE() << "plan accepted a 6-row task on a 5-joint arm";
  } catch (const InvalidArgument& e) {
    expect_clear(e);
  }
  // a free-axis pose (5 rows) fits the 5 joints
  o.task = std::make_shared<PoseTask>("z");
  EXPECT_NO_THROW(taylorik::Stepper(r, q0, o));
}

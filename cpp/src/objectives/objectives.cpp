// The built-in objectives of Eq. 3 (one small class each; see their headers).
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "../format.hpp"
#include "taylorik/errors.hpp"
#include "taylorik/objectives/joint_limits.hpp"
#include "taylorik/objectives/manipulability.hpp"
#include "taylorik/objectives/obstacles.hpp"
#include "taylorik/objectives/repetitive_motion.hpp"

namespace taylorik::objectives {
namespace {

using detail::str;
using detail::vec_str;

void check_gain(const std::string& who, const char* name, double v, const char* unit) {
  if (!(v >= 0.0) || !std::isfinite(v)) {
    throw InvalidArgument(who + ": " + name + " = " + str(v) + " " + unit + ": must be finite and >= 0");
  }
}

// A smooth ramp: 0 for x ≤ 0, rising as x³ (C² at 0), so that the push does
// not put a kink in q(t) (which the formula's order needs smooth).
double ramp(double x) { return x > 0.0 ? x * x * x : 0.0; }

}  // namespace

// ---- RepetitiveMotion ----------------------------------------------------

RepetitiveMotion::RepetitiveMotion(double gain, std::optional<Eigen::VectorXd> q_home)
    : gain_(gain), q_home_(std::move(q_home)) {
  check_gain("RepetitiveMotion", "gain", gain, "1/s");
  if (q_home_ && !q_home_->allFinite()) throw InvalidArgument("RepetitiveMotion: q_home must be finite");
}

std::string RepetitiveMotion::name() const { return "RepetitiveMotion(gain=" + str(gain_) + ")"; }

void RepetitiveMotion::add_velocity(const ObjectiveContext& c, double* u) const {
  const int n = c.robot.dof();
  const double* home = q_home_ ? q_home_->data() : c.q0;
  for (int i = 0; i < n; ++i) u[i] -= gain_ * (c.q[i] - home[i]);
}

void RepetitiveMotion::check(const Robot& robot, const Eigen::VectorXd&) const {
  if (!q_home_) return;
  if (q_home_->size() != robot.dof()) {
    throw InvalidArgument("RepetitiveMotion: q_home has " + std::to_string(q_home_->size()) +
                          " entries; this robot has dof = " + std::to_string(robot.dof()));
  }
  for (int i = 0; i < robot.dof(); ++i) {
    if ((*q_home_)(i) < robot.lower()(i) || (*q_home_)(i) > robot.upper()(i)) {
      throw InvalidArgument("RepetitiveMotion: q_home[" + std::to_string(i) + "] = " + str((*q_home_)(i)) +
                            " is outside joint '" + robot.joint_names()[i] + "''s limits [" +
                            str(robot.lower()(i)) + ", " + str(robot.upper()(i)) + "]");
    }
  }
}

// ---- JointLimits -----------------------------------------------------------

JointLimits::JointLimits(double margin, double gain, bool hard, Infeasible infeasible)
    : margin_(margin), gain_(gain), hard_(hard), infeasible_(infeasible) {
  check_gain("JointLimits", "margin", margin, "rad or m");
  check_gain("JointLimits", "gain", gain, "1/s");
}

std::string JointLimits::name() const {
  return "JointLimits(margin=" + str(margin_) + ", gain=" + str(gain_) + (hard_ ? "" : ", hard=False") + ")";
}

void JointLimits::add_velocity(const ObjectiveContext& c, double* u) const {
  if (!(margin_ > 0.0)) return;
  const Eigen::VectorXd &lo = c.robot.lower(), &hi = c.robot.upper();
  for (int i = 0; i < c.robot.dof(); ++i) {
    // inside the margin the push grows as (depth/margin)³, in rad/s per gain
    const double below = (lo(i) + margin_ - c.q[i]) / margin_, above = (c.q[i] - (hi(i) - margin_)) / margin_;
    u[i] += gain_ * margin_ * (ramp(below) - ramp(above));
  }
}

void JointLimits::check(const Robot& robot, const Eigen::VectorXd& q0) const {
  for (int i = 0; i < robot.dof(); ++i) {
    if (q0(i) < robot.lower()(i) || q0(i) > robot.upper()(i)) {
      throw InvalidArgument("JointLimits: q0[" + std::to_string(i) + "] = " + str(q0(i)) +
                            " is outside joint '" + robot.joint_names()[i] + "''s limits [" +
                            str(robot.lower()(i)) + ", " + str(robot.upper()(i)) + "]");
    }
  }
}

// ---- Obstacles -------------------------------------------------------------

Obstacles::Obstacles(std::vector<Sphere> spheres, double margin, double gain, double link_radius,
                     double influence)
    : spheres_(std::move(spheres)),
      margin_(margin),
      gain_(gain),
      link_radius_(link_radius),
      influence_(influence) {
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    if (!spheres_[i].center.allFinite()) {
      throw InvalidArgument("Obstacles: spheres[" + std::to_string(i) + "] has a non-finite centre");
    }
    if (!(spheres_[i].radius > 0.0) || !std::isfinite(spheres_[i].radius)) {
      throw InvalidArgument("Obstacles: spheres[" + std::to_string(i) + "] has radius " +
                            str(spheres_[i].radius) + " m: must be finite and > 0");
    }
  }
  check_gain("Obstacles", "margin", margin, "m");
  if (!(influence > 0.0) || !std::isfinite(influence)) {
    throw InvalidArgument("Obstacles: influence = " + str(influence) + " m: must be finite and > 0");
  }
  check_gain("Obstacles", "gain", gain, "m/s");
  check_gain("Obstacles", "link_radius", link_radius, "m");
}

std::string Obstacles::name() const {
  return "Obstacles(" + std::to_string(spheres_.size()) + " spheres, margin=" + str(margin_) + ")";
}

namespace {
// The point of segment [a, b] closest to c, and its fraction s along the segment.
Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   const Eigen::Vector3d& c, double* fraction = nullptr) {
  const Eigen::Vector3d d = b - a;
  const double len2 = d.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((c - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  if (fraction) *fraction = s;
  return a + s * d;
}
}  // namespace

void Obstacles::add_velocity(const ObjectiveContext& c, double* u) const {
  const FlatChain& chain = c.robot.flat_chain();
  const int n = chain.dof();
  double origins[3 * (FlatChain::kMaxJoints + 2)], axes[3 * FlatChain::kMaxJoints];
  chain.joint_frames(c.q, origins, axes);
  const Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>> O(origins, 3, n + 2), Z(axes, 3, n);
  for (const Sphere& s : spheres_) {
    // segment i runs from point i to point i+1 and moves with joints 0 … i−1
    for (int i = 0; i <= n; ++i) {
      double along = 0.0;
      const Eigen::Vector3d x = closest_on_segment(O.col(i), O.col(i + 1), s.center, &along);
      const Eigen::Vector3d away = x - s.center;
      const double dist = away.norm();
      const double clearance = dist - s.radius - link_radius_;
      if (clearance >= margin_ + influence_ || dist == 0.0) continue;
      // x: 0 at the band's outer edge, 1 at the margin; the barrier x³/(1 − x)
      // is capped past the margin (1 − x ≥ 1e-3) so that u stays finite there
      const double depth = (margin_ + influence_ - clearance) / influence_;
      const double w = gain_ * ramp(depth) / std::max(1.0 - depth, 1e-3);
      const Eigen::Vector3d push = w / dist * away;
      for (int j = 0; j < i; ++j) {
        // a prismatic joint just before the segment stretches it: its point moves by the fraction along
        const double slide = j == i - 1 ? along : 1.0;
        const Eigen::Vector3d column = chain.revolute(j) ? Eigen::Vector3d(Z.col(j).cross(x - O.col(j + 1)))
                                                         : Eigen::Vector3d(slide * Z.col(j));
        u[j] += column.dot(push);
      }
    }
  }
}

double Obstacles::clearance(const Robot& robot, const double* q) const {
  const FlatChain& chain = robot.flat_chain();
  const int n = chain.dof();
  double origins[3 * (FlatChain::kMaxJoints + 2)], axes[3 * FlatChain::kMaxJoints];
  chain.joint_frames(q, origins, axes);
  const Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>> O(origins, 3, n + 2);
  double best = std::numeric_limits<double>::infinity();
  for (const Sphere& s : spheres_) {
    for (int i = 0; i <= n; ++i) {
      const Eigen::Vector3d x = closest_on_segment(O.col(i), O.col(i + 1), s.center);
      best = std::min(best, (x - s.center).norm() - s.radius - link_radius_);
    }
  }
  return best;
}

void Obstacles::check(const Robot& robot, const Eigen::VectorXd& q0) const {
  const double c = clearance(robot, q0.data());
  if (c <= 0.0) {
    throw InvalidArgument("Obstacles: the arm at q0 is inside an obstacle (clearance " + str(c) +
                          " m): start it clear of every sphere");
  }
  if (c < margin_) {
    throw InvalidArgument("Obstacles: the arm at q0 is " + str(c) +
                          " m from an obstacle, closer than margin = " + str(margin_) +
                          " m: start it farther away or lower the margin");
  }
}

// ---- Manipulability ----------------------------------------------------------

Manipulability::Manipulability(double gain, bool orientation) : gain_(gain), orientation_(orientation) {
  check_gain("Manipulability", "gain", gain, "1/s");
}

std::string Manipulability::name() const { return "Manipulability(gain=" + str(gain_) + ")"; }

double Manipulability::value(const Robot& robot, const double* q) const {
  const FlatChain& chain = robot.flat_chain();
  const int n = chain.dof(), rows = orientation_ ? 6 : 3;
  double J[6 * FlatChain::kMaxJoints];
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  chain.evaluate(q, p, R, J);
  const Eigen::Map<const Eigen::Matrix<double, 6, Eigen::Dynamic>> J6(J, 6, n);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> A(rows, rows);  // on the stack
  A.noalias() = J6.topRows(rows) * J6.topRows(rows).transpose();
  return std::sqrt(std::max(0.0, A.determinant()));
}

void Manipulability::add_velocity(const ObjectiveContext& c, double* u) const {
  const int n = c.robot.dof();
  constexpr double eps = 1e-6;
  double q[FlatChain::kMaxJoints];
  std::copy(c.q, c.q + n, q);
  for (int i = 0; i < n; ++i) {
    q[i] = c.q[i] + eps;
    const double up = value(c.robot, q);
    q[i] = c.q[i] - eps;
    const double down = value(c.robot, q);
    q[i] = c.q[i];
    u[i] += gain_ * (up - down) / (2 * eps);
  }
}

void Custom::add_velocity(const ObjectiveContext& c, double* u) const { fn_(c.q, c.t, u); }

}  // namespace taylorik::objectives

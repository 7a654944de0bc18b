#include "taylorik/flat_chain.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "taylorik/errors.hpp"

namespace taylorik {
namespace {

Eigen::Isometry3d to_eigen(const KDL::Frame& f) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    T.translation()(i) = f.p(i);
    for (int j = 0; j < 3; ++j) T.linear()(i, j) = f.M(i, j);
  }
  return T;
}

Eigen::Vector3d to_eigen(const KDL::Vector& v) { return {v.x(), v.y(), v.z()}; }

// A rotation Q = [x y a] whose third column is the unit vector a, exact to a
// few ulps for every direction of a (Duff et al., "Building an Orthonormal
// Basis, Revisited", JCGT 2017). The shortest-arc rotation from z to a
// (Eigen's FromTwoVectors) is not: it divides by 1 + a_z, which loses all
// precision as a approaches −z (an axis flipped by rpy ≈ π, common in CAD
// exports). Any Q with Q e_z = a serves: Rot(a, q) = Q Rz(q) Qᵀ for each.
Eigen::Matrix3d basis_with_z(const Eigen::Vector3d& a) {
  const double sign = std::copysign(1.0, a.z());
  const double s = -1.0 / (sign + a.z());
  const double b = a.x() * a.y() * s;
  Eigen::Matrix3d Q;
  Q.col(0) << 1.0 + sign * a.x() * a.x() * s, sign * b, -sign * a.x();
  Q.col(1) << b, sign + a.y() * a.y() * s, -a.y();
  Q.col(2) = a;
  return Q;
}

bool is_rotation(KDL::Joint::JointType t) {
  return t == KDL::Joint::RotAxis || t == KDL::Joint::RotX || t == KDL::Joint::RotY || t == KDL::Joint::RotZ;
}

}  // namespace

FlatChain::FlatChain(const KDL::Chain& chain) {
  // acc: the constant transform gathered since the last joint.
  Eigen::Isometry3d acc = Eigen::Isometry3d::Identity();
  for (const KDL::Segment& s : chain.segments) {
    const KDL::Joint& joint = s.getJoint();
    const Eigen::Isometry3d F0 = to_eigen(s.pose(0.0));
    if (joint.getType() == KDL::Joint::Fixed) {
      acc = acc * F0;
      continue;
    }
    if (joint.getType() > KDL::Joint::TransZ) {
      throw UrdfError("joint '" + joint.getName() + "' has a type the one-pass kinematics do not know");
    }
    const Eigen::Matrix3d Q = basis_with_z(to_eigen(joint.JointAxis()).normalized());
    // The joint's motion, in the frame before the segment, is Trans(o) Rot(a, q)
    // Trans(−o) for a rotation about the axis through o, or Trans(q a) for a
    // translation; with Rot(a, q) = Q Rz(q) Qᵀ both become a z motion between
    // constant transforms.
    const Eigen::Isometry3d prev = acc;
    Eigen::Isometry3d before = acc, after = Eigen::Isometry3d::Identity();
    if (is_rotation(joint.getType())) {
      const Eigen::Vector3d o = to_eigen(joint.JointOrigin());
      before.translate(o);
      after.translate(-o);
    }
    before.rotate(Q);
    after = Eigen::Isometry3d(Q.transpose()) * after * F0;
    if (joints_.size() == kMaxJoints) {
      throw UrdfError("the chain has more than " + std::to_string(kMaxJoints) +
                      " movable joints, the most the one-pass kinematics take");
    }
    joints_.push_back({before.linear(), before.translation(), is_rotation(joint.getType()),
                       before.linear().isIdentity(0.0)});
    acc = after;
    // KDL evaluates a joint at scale·q + offset; the model above assumes 1 and 0
    // (as every URDF joint has): check it reproduces the segment at q = 1. The
    // construction is exact to a few ulps for every axis direction, so the
    // tolerance is rounding-sized, scaled by the lengths involved.
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    if (is_rotation(joint.getType())) {
      motion.rotate(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()));
    } else {
      motion.translate(Eigen::Vector3d::UnitZ());
    }
    const Eigen::Isometry3d model = before * motion * after;
    const Eigen::Isometry3d kdl = prev * to_eigen(s.pose(1.0));
    const double scale = 1.0 + prev.translation().norm() + F0.translation().norm();
    if (!(model.matrix() - kdl.matrix()).isZero(1e-12 * scale)) {
      throw UrdfError("joint '" + joint.getName() +
                      "' has a scale or offset, which the one-pass kinematics do not support");
    }
  }
  tip_R_ = acc.linear();
  tip_p_ = acc.translation();
}

// One pass down the chain. Full: the tip rotation R and the 6×dof Jacobian J;
// otherwise only the 3×dof linear rows (R untouched), for position tasks.
template <bool Full>
void FlatChain::pass(const double* q, Eigen::Vector3d& p, Eigen::Matrix3d* R, double* J) const {
  const int n = dof();
  constexpr int rows = Full ? 6 : 3;
  // The sines and cosines first: independent of each other, they pipeline,
  // while the frame product below is one serial chain.
  double sines[kMaxJoints], cosines[kMaxJoints];
  for (int j = 0; j < n; ++j) {
    sines[j] = std::sin(q[j]);
    cosines[j] = std::cos(q[j]);
  }
  // The joint axes z_j: in J's angular rows, or on the stack for position only.
  double axes_only[Full ? 1 : 3 * kMaxJoints];
  double* const axes = Full ? J + 3 : axes_only;
  // The frame as three column vectors in locals: they stay in registers,
  // where a 3×3 matrix temporary makes the compiler store scalars and reload
  // pairs (a store-forwarding stall per joint).
  Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ(),
                  o = Eigen::Vector3d::Zero();
  // Forced inline: GCC keeps it out of line in the full pass otherwise, and a
  // call per joint slows the kinematics down (benchmarks/README.md).
  auto apply = [&](const Eigen::Matrix3d& C, const Eigen::Vector3d& t, bool identity)
      __attribute__((always_inline)) {
    o += x * t(0) + y * t(1) + z * t(2);
    if (identity) return;
    const Eigen::Vector3d nx = x * C(0, 0) + y * C(1, 0) + z * C(2, 0);
    const Eigen::Vector3d ny = x * C(0, 1) + y * C(1, 1) + z * C(2, 1);
    z = x * C(0, 2) + y * C(1, 2) + z * C(2, 2);
    x = nx;
    y = ny;
  };
  for (int j = 0; j < n; ++j) {
    const Joint& c = joints_[j];
    apply(c.R, c.p, c.identity);
    Eigen::Map<Eigen::Vector3d> linear(J + rows * j), angular(axes + rows * j);
    if (c.revolute) {
      // p_j (the joint's origin) is parked in the linear rows until the tip is known.
      linear = o;
      angular = z;
      const double s = sines[j], cq = cosines[j];
      const Eigen::Vector3d nx = cq * x + s * y;
      y = cq * y - s * x;
      x = nx;
    } else {
      linear = z;
      if constexpr (Full) angular.setZero();
      o += q[j] * z;
    }
  }
  if constexpr (Full) {
    apply(tip_R_, tip_p_, false);
    R->col(0) = x;
    R->col(1) = y;
    R->col(2) = z;
  } else {
    o += x * tip_p_(0) + y * tip_p_(1) + z * tip_p_(2);  // the tip's rotation is not needed
  }
  p = o;
  for (int j = 0; j < n; ++j) {
    if (!joints_[j].revolute) continue;
    Eigen::Map<Eigen::Vector3d> linear(J + rows * j);
    const Eigen::Map<const Eigen::Vector3d> angular(axes + rows * j);
    linear = angular.cross(p - linear);
  }
}

void FlatChain::joint_frames(const double* q, double* origins, double* axes) const {
  // Plain and not fused: link models call it once per step, not per row.
  const int n = dof();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d o = Eigen::Vector3d::Zero();
  Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic>> O(origins, 3, n + 2), Z(axes, 3, n);
  O.col(0) = o;
  for (int j = 0; j < n; ++j) {
    const Joint& c = joints_[j];
    o += R * c.p;
    R = R * c.R;
    O.col(j + 1) = o;
    Z.col(j) = R.col(2);
    if (c.revolute) {
      R = R * Eigen::AngleAxisd(q[j], Eigen::Vector3d::UnitZ()).toRotationMatrix();
    } else {
      o += q[j] * R.col(2);
    }
  }
  O.col(n + 1) = o + R * tip_p_;
}

void FlatChain::evaluate(const double* q, Eigen::Vector3d& p, Eigen::Matrix3d& R, double* J) const {
  pass<true>(q, p, &R, J);
}

void FlatChain::position_jacobian(const double* q, Eigen::Vector3d& p, double* Jv) const {
  pass<false>(q, p, nullptr, Jv);
}

}  // namespace taylorik

// The few SO(3) maps the orientation tasks and the start-up need, written
// here because Eigen has exp/log (AngleAxis, Quaternion) but not the left
// Jacobian and its inverse. Rotation vectors in the base frame: R = exp([φ]×).
#pragma once

#include <Eigen/Geometry>
#include <cmath>

namespace taylorik::so3 {

inline Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d W;
  W << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return W;
}

/// log(R) as a rotation vector, angle in [0, π]. Through the quaternion
/// (Eigen converts from the largest diagonal pivot, so it stays exact near
/// π, where the trace formula acos((tr R − 1)/2) loses half the digits) and
/// θ = 2 atan2(|v|, w), exact near 0 too.
inline Eigen::Vector3d log(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-8) return (2.0 / q.w()) * q.vec();  // θ/s = (2/w)(1 − s²/3w² + …)
  return (2.0 * std::atan2(s, q.w()) / s) * q.vec();
}

inline Eigen::Matrix3d exp(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  if (theta == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(theta, phi / theta).toRotationMatrix();
}

/// Left Jacobian J_l(φ): d/dt exp(φ(t)) = [J_l(φ) φ̇]× exp(φ).
inline Eigen::Matrix3d left_jacobian(const Eigen::Vector3d& phi) {
  const double t = phi.norm(), t2 = t * t;
  const Eigen::Matrix3d W = hat(phi);
  // (1 − cos θ)/θ² and (θ − sin θ)/θ³, by their series below 1e-3 (cancellation)
  const double a = t < 1e-3 ? 0.5 - t2 / 24 : (1 - std::cos(t)) / t2;
  const double b = t < 1e-3 ? 1.0 / 6 - t2 / 120 : (t - std::sin(t)) / (t2 * t);
  return Eigen::Matrix3d::Identity() + a * W + b * W * W;
}

/// Its inverse J_l⁻¹(φ) = I − ½[φ]× + (1/θ² − cot(θ/2)/(2θ))[φ]×², for θ < π
/// (at θ = π the log itself is ambiguous).
inline Eigen::Matrix3d left_jacobian_inverse(const Eigen::Vector3d& phi) {
  const double t = phi.norm(), t2 = t * t;
  const Eigen::Matrix3d W = hat(phi);
  const double c =
      t < 1e-2 ? 1.0 / 12 + t2 / 720 + t2 * t2 / 30240 : 1 / t2 - std::cos(t / 2) / (2 * t * std::sin(t / 2));
  return Eigen::Matrix3d::Identity() - 0.5 * W + c * W * W;
}

}  // namespace taylorik::so3

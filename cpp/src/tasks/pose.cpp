#include "taylorik/tasks/pose.hpp"

#include "../so3.hpp"
#include "taylorik/errors.hpp"

namespace taylorik {

PoseTask::PoseTask(const std::string& free_axis)
    : free_axis_(free_axis.empty()  ? -1
                 : free_axis == "x" ? 0
                 : free_axis == "y" ? 1
                 : free_axis == "z" ? 2
                                    : -2) {
  if (free_axis_ == -2) {
    throw InvalidArgument("free_axis = '" + free_axis +
                          "': accepted are 'x', 'y', 'z' (the tool axis left free) or none");
  }
}

std::string PoseTask::name() const {
  return free_axis_ < 0 ? "PoseTask()" : std::string("PoseTask(free_axis='") + "xyz"[free_axis_] + "')";
}

void PoseTask::evaluate(const Workspace& ws, const Reference& ref, double* e, double* v, double* J) const {
  const int m = rows(), n = ws.robot().dof();
  const Eigen::Vector3d& p = ws.position();
  const Eigen::Matrix3d& R = ws.rotation();
  const auto linear = ws.linear();
  const auto angular = ws.angular();
  Eigen::Map<Eigen::MatrixXd> Jm(J, m, n);
  for (int i = 0; i < 3; ++i) {
    e[i] = p(i) - ref.p(i);
    v[i] = ref.pdot(i);
  }
  Jm.topRows<3>() = linear;
  if (free_axis_ < 0) {
    const Eigen::Matrix3d X = R * ref.R.transpose();
    const Eigen::Vector3d eR = so3::log(X);
    const Eigen::Matrix3d Jinv = so3::left_jacobian_inverse(eR);
    Eigen::Map<Eigen::Vector3d>(e + 3) = eR;
    Eigen::Map<Eigen::Vector3d>(v + 3) = Jinv * (X * ref.omega);
    Jm.bottomRows<3>().noalias() = Jinv * angular;
    return;
  }
  const Eigen::Vector3d u = R.col(free_axis_);
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d b = ref.R.col((free_axis_ + 1 + i) % 3);
    e[3 + i] = b.dot(u);
    v[3 + i] = -ref.omega.cross(b).dot(u);
    Jm.row(3 + i).noalias() = u.cross(b).transpose() * angular;
  }
}

}  // namespace taylorik

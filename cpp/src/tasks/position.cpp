#include "taylorik/tasks/position.hpp"

#include "taylorik/errors.hpp"

namespace taylorik {

PositionTask::PositionTask(const std::string& axes) {
  for (const char a : axes) {
    const int i = a == 'x' ? 0 : a == 'y' ? 1 : a == 'z' ? 2 : -1;
    if (i < 0) {
      throw InvalidArgument("axes = '" + axes + "': give 1 to 3 distinct axes out of x, y, z");
    }
    for (const int j : axes_) {
      if (i == j) throw InvalidArgument("axes = '" + axes + "' repeats axis " + std::string(1, a));
    }
    axes_.push_back(i);
  }
  if (axes_.empty()) throw InvalidArgument("axes = '': give 1 to 3 distinct axes out of x, y, z");
}

std::string PositionTask::name() const {
  std::string s;
  for (const int i : axes_) s += "xyz"[i];
  return "PositionTask('" + s + "')";
}

void PositionTask::evaluate(const Workspace& ws, const Reference& ref, double* e, double* v,
                            double* J) const {
  const int m = rows(), n = ws.robot().dof();
  const Eigen::Vector3d& p = ws.position();
  const auto linear = ws.linear();
  if (m == 3 && axes_[0] == 0 && axes_[1] == 1 && axes_[2] == 2) {  // x, y, z: whole blocks
    Eigen::Map<Eigen::Vector3d>{e} = p - ref.p;
    Eigen::Map<Eigen::Vector3d>{v} = ref.pdot;
    Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic>>(J, 3, n) = linear;
    return;
  }
  for (int i = 0; i < m; ++i) {
    e[i] = p(axes_[i]) - ref.p(i);
    v[i] = ref.pdot(i);
    for (int j = 0; j < n; ++j) J[i + m * j] = linear(axes_[i], j);
  }
}

}  // namespace taylorik

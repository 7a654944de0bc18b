#include "taylorik/options.hpp"

#include <cmath>
#include <sstream>

#include "format.hpp"
#include "taylorik/errors.hpp"
#include "taylorik/tasks/position.hpp"

namespace taylorik {
namespace {

using detail::str;

}  // namespace

std::shared_ptr<const Task> PlanOptions::default_task() {
  static const std::shared_ptr<const Task> xyz = std::make_shared<PositionTask>("xyz");
  return xyz;
}

void PlanOptions::validate(const Robot& robot) const {
  if (!(sigma > 0.0) || !std::isfinite(sigma)) {
    throw InvalidArgument("sigma = " + str(sigma) + " s: the sampling time must be finite and > 0");
  }
  const auto [h_lo, h_hi] = formula.convergent_h();
  if (!std::isfinite(h) || (check_h && !(h > h_lo && h < h_hi))) {
    throw InvalidArgument("h = " + str(h) + ": formula '" + formula.name() + "' converges only for " +
                          str(h_lo) + " < h < " + str(h_hi) +
                          (std::isfinite(h) ? " (pass check_h = false to run it anyway)" : ""));
  }
  if (!(damping >= 0.0) || !std::isfinite(damping)) {
    throw InvalidArgument("damping = " + str(damping) + " m: must be finite and >= 0");
  }
  if (!(singular_threshold >= 0.0) || !std::isfinite(singular_threshold)) {
    throw InvalidArgument("singular_threshold = " + str(singular_threshold) + ": must be finite and >= 0");
  }
  if (!(max_error_growth > 0.0) || !(max_joint_step > 0.0)) {
    throw InvalidArgument("max_error_growth and max_joint_step must be > 0");
  }
  if (!task) throw InvalidArgument("task is empty: give a PositionTask or a PoseTask");
  if (task->rows() > robot.dof()) {
    throw InvalidArgument("task " + task->name() + " has " + std::to_string(task->rows()) +
                          " rows but the arm has only " + std::to_string(robot.dof()) +
                          " joints: a task needs at most as many rows as there are joints");
  }
  if (backend == Backend::onepass) robot.flat_chain();  // throws if the chain is too long for it
}

}  // namespace taylorik

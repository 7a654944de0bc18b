// Joint limits from the URDF, held two ways: a smooth push back into the safe
// range within `margin` of a limit (in the null space, so it costs the task
// nothing), and a hard guarantee by saturation in the null space (SNS: Flacco,
// De Luca and Khatib, IEEE T-RO 2015): a step that would cross a limit puts
// that joint on the limit and re-solves the task with the other joints.
#pragma once

#include "taylorik/objective.hpp"

namespace taylorik::objectives {

class JointLimits final : public Objective {
 public:
  /// What a step does when no joint assignment keeps both the limits and the task.
  enum class Infeasible {
    stop,   ///< the run stops (Status::limits), naming the joint and the time
    relax,  ///< the limits win: the task's accuracy is given up for that step
  };
  /// \param[in] margin (rad or m) ≥ 0: the push starts this far from a limit
  /// \param[in] gain   (1/s) ≥ 0: its strength
  /// \param[in] hard   saturate at the limits (never crossed while the task is feasible)
  /// \param[in] infeasible what to do when they cannot both hold
  /// \throws InvalidArgument for negative or non-finite margin or gain
  explicit JointLimits(double margin = 0.2, double gain = 20.0, bool hard = true,
                       Infeasible infeasible = Infeasible::stop);
  std::string name() const override;
  void add_velocity(const ObjectiveContext& c, double* u) const override;
  /// q0 inside the limits (joints without limits are ignored: continuous joints).
  void check(const Robot& robot, const Eigen::VectorXd& q0) const override;
  double margin() const { return margin_; }
  double gain() const { return gain_; }
  bool hard() const { return hard_; }
  Infeasible infeasible() const { return infeasible_; }

 private:
  double margin_, gain_;
  bool hard_;
  Infeasible infeasible_;
};

}  // namespace taylorik::objectives

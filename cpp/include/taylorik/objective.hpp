// A null-space objective of the paper's Eq. 3: q̇ = J⁺(ṗ − μ e) + (I − J⁺J) u,
// u chosen by an optimisation criterion. Objectives add up.
#pragma once

#include <Eigen/Core>
#include <string>

#include "taylorik/robot.hpp"

namespace taylorik {

/// What an objective sees at step k.
struct ObjectiveContext {
  const Robot& robot;
  const double* q;   ///< q_k (dof values, rad or m)
  const double* q0;  ///< the run's initial q (dof values)
  double t;          ///< t_k = kσ (s)
};

class Objective {
 public:
  virtual ~Objective() = default;
  /// Short description, e.g. "RepetitiveMotion(gain=5)".
  virtual std::string name() const = 0;
  /// Add this objective's joint velocity u(q_k, t_k) (rad/s or m/s) into u (dof values).
  virtual void add_velocity(const ObjectiveContext& c, double* u) const = 0;
  /// Throw InvalidArgument, naming the parameter, if the objective does not suit
  /// the robot or the start q0 (called when a run is made and at reset).
  virtual void check(const Robot& robot, const Eigen::VectorXd& q0) const {
    (void)robot;
    (void)q0;
  }
};

}  // namespace taylorik

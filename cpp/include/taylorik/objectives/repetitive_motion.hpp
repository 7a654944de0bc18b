// Repetitive motion: u = −κ (q − q_home), so that a closed path brings the
// joints back to where they started instead of drifting.
#pragma once

#include <optional>

#include "taylorik/objective.hpp"

namespace taylorik::objectives {

class RepetitiveMotion final : public Objective {
 public:
  /// \param[in] gain   κ ≥ 0 (1/s)
  /// \param[in] q_home the home configuration (rad or m); the run's q0 if empty
  /// \throws InvalidArgument for a negative or non-finite gain or a non-finite q_home
  explicit RepetitiveMotion(double gain = 5.0, std::optional<Eigen::VectorXd> q_home = std::nullopt);
  std::string name() const override;
  void add_velocity(const ObjectiveContext& c, double* u) const override;
  void check(const Robot& robot, const Eigen::VectorXd& q0) const override;
  double gain() const { return gain_; }
  const std::optional<Eigen::VectorXd>& q_home() const { return q_home_; }

 private:
  double gain_;
  std::optional<Eigen::VectorXd> q_home_;
};

}  // namespace taylorik::objectives

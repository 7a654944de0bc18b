// Ascend the manipulability √det(J Jᵀ) of the tip's position rows (and its
// angular rows with `orientation`), away from singular configurations.
#pragma once

#include <functional>
#include <string>

#include "taylorik/objective.hpp"

namespace taylorik::objectives {

class Manipulability final : public Objective {
 public:
  /// \param[in] gain        (1/s per unit of manipulability) ≥ 0
  /// \param[in] orientation include the angular rows (6×n instead of 3×n)
  explicit Manipulability(double gain = 1.0, bool orientation = false);
  std::string name() const override;
  /// u = gain ∇w by central differences (step 1e-6 rad: truncation ~1e-12
  /// relative, rounding ~1e-10): 2·dof kinematics evaluations per step.
  void add_velocity(const ObjectiveContext& c, double* u) const override;
  /// w(q) = √det(J Jᵀ).
  double value(const Robot& robot, const double* q) const;
  double gain() const { return gain_; }
  bool orientation() const { return orientation_; }

 private:
  double gain_;
  bool orientation_;
};

/// An objective given as a function u = fn(q, t) (for prototyping; from
/// Python it holds the GIL at every step).
class Custom final : public Objective {
 public:
  using Function = std::function<void(const double* q, double t, double* u)>;
  Custom(std::string name, Function fn) : name_(std::move(name)), fn_(std::move(fn)) {}
  std::string name() const override { return name_; }
  void add_velocity(const ObjectiveContext& c, double* u) const override;

 private:
  std::string name_;
  Function fn_;
};

}  // namespace taylorik::objectives

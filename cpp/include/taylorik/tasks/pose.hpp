// Position and orientation of the tool: the full pose (6 rows) or the
// position and one tool axis's direction (5 rows, rotation about it free).
#pragma once

#include <string>

#include "taylorik/task.hpp"

namespace taylorik {

/// Rows 0-2: e = p(q) − p_d (m), v = ṗ_d, J = linear rows.
/// Full pose, rows 3-5: e_R = log(R(q) R_dᵀ), the rotation vector (rad, base
/// frame) turning R_d into R; J = J_l⁻¹(e_R) J_ω and v = J_l⁻¹(e_R) R R_dᵀ ω_d,
/// with J_l the left Jacobian of SO(3): the exact derivatives of e_R, which
/// reduce to J_ω and ω_d as e_R → 0.
/// Free axis a (one of the tool's x, y, z), rows 3-4: with u = R e_a the tool
/// axis and b1, b2 the desired frame's other two axes, e = (b1·u, b2·u) (the
/// sine of the axis's tilt, ≈ rad), J rows (u × b_i)ᵀ J_ω, v_i = −(ω_d × b_i)·u.
class PoseTask final : public Task {
 public:
  /// \param[in] free_axis "" for the full pose, or "x", "y", "z": the tool
  ///            axis whose direction is held while rotation about it is free
  /// \throws InvalidArgument for any other value
  explicit PoseTask(const std::string& free_axis = "");
  int rows() const override { return free_axis_ < 0 ? 6 : 5; }
  int position_rows() const override { return 3; }
  std::vector<int> position_axes() const override { return {0, 1, 2}; }
  bool needs_rotation() const override { return true; }
  std::string name() const override;
  void evaluate(const Workspace& ws, const Reference& ref, double* e, double* v, double* J) const override;
  /// The free tool axis: 0, 1, 2, or −1 for none (full pose).
  int free_axis() const { return free_axis_; }

 private:
  int free_axis_;
};

}  // namespace taylorik

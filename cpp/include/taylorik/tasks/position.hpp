// The paper's task: the tip position on 1 to 3 of the base axes.
#pragma once

#include <string>
#include <vector>

#include "taylorik/task.hpp"

namespace taylorik {

/// e = f(q) − p on the chosen axes of the base frame (m), J their linear
/// Jacobian rows, v = ṗ.
class PositionTask final : public Task {
 public:
  /// \param[in] axes 1 to 3 distinct letters out of "xyz", in the order of the rows
  /// \throws InvalidArgument otherwise
  explicit PositionTask(const std::string& axes = "xyz");
  int rows() const override { return static_cast<int>(axes_.size()); }
  int position_rows() const override { return rows(); }
  std::vector<int> position_axes() const override { return axes_; }
  bool needs_rotation() const override { return false; }
  std::string name() const override;
  void evaluate(const Workspace& ws, const Reference& ref, double* e, double* v, double* J) const override;
  /// Base axes of the rows: 0 = x, 1 = y, 2 = z.
  const std::vector<int>& axes() const { return axes_; }

 private:
  std::vector<int> axes_;
};

}  // namespace taylorik

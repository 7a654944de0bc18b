#include "taylorik/formula.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "taylorik/errors.hpp"

namespace taylorik {

Formula::Formula(std::string name, std::vector<double> c, double b)
    : name_(std::move(name)), c_(std::move(c)), b_(b), h_max_(0.0) {
  if (c_.empty() || c_.size() > kMaxSteps) {
    throw InvalidArgument("formula '" + name_ + "': c has " + std::to_string(c_.size()) +
                          " entries; accepted are 1 to " + std::to_string(kMaxSteps));
  }
  double sum = 0.0;
  for (double cj : c_) {
    if (!std::isfinite(cj)) throw InvalidArgument("formula '" + name_ + "': c must be finite");
    sum += cj;
  }
  if (!std::isfinite(b_)) throw InvalidArgument("formula '" + name_ + "': b must be finite");
  if (std::abs(sum - 1.0) > 1e-12) {
    throw InvalidArgument("formula '" + name_ + "': the coefficients c must sum to 1 (they sum to " +
                          std::to_string(sum) + "), else q = const is not a fixed point");
  }
  // The stable set of h starts at 0 for a zero-stable formula; step up until
  // the spectral radius reaches 1, then bisect the edge to full precision.
  // The scan asks for a margin of 1e-9, so that roots lying on the unit circle
  // (a formula that is not zero-stable) are not let through by rounding.
  const double dh = 1e-3, h_scan_end = 10.0, margin = 1e-9;
  double lo = 0.0, hi = dh;
  while (hi < h_scan_end && spectral_radius(hi) < 1.0 - margin) {
    lo = hi;
    hi += dh;
  }
  if (lo > 0.0) {
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (spectral_radius(mid) < 1.0 ? lo : hi) = mid;
    }
  }
  h_max_ = lo;
}

// The built-in formulas are made once: the constructor's scan for h_max
// solves ~700 companion eigenproblems (3 ms, half of a σ = 0.001 PUMA560 run),
// and every PlanOptions starts from taylor().
Formula Formula::euler() {
  static const Formula f("euler", {1.0}, 1.0);
  return f;
}

Formula Formula::taylor() {
  static const Formula f("taylor", {5.0 / 24, 1.0 / 2, 1.0 / 4, 1.0 / 6, -1.0 / 8}, 2.0);
  return f;
}

Formula Formula::by_name(const std::string& name) {
  if (name == "euler") return euler();
  if (name == "taylor") return taylor();
  throw InvalidArgument("formula '" + name + "' is unknown; the built-in ones are 'euler', 'taylor'");
}

int Formula::order() const {
  // Expanding q(t+σ) = Σ c_j q(t−jσ) + bσ q'(t) in σ gives, for the σ^r term,
  // 1 = Σ c_j (−j)^r + b[r = 1]; meeting r = 0 … p−1 leaves an O(σ^p) local
  // error, which the error feedback h keeps as the tracking error's order.
  // Relative tolerance: the terms grow like j^r.
  for (int r = 0;; ++r) {
    double rhs = (r == 1) ? b_ : 0.0, scale = 1.0 + std::abs(rhs);
    for (std::size_t j = 0; j < c_.size(); ++j) {
      const double term = c_[j] * std::pow(-double(j), r);
      rhs += term;
      scale += std::abs(term);
    }
    if (std::abs(rhs - 1.0) > 1e-13 * scale || r > 2 * static_cast<int>(c_.size()) + 2) return r;
  }
}

std::pair<double, double> Formula::convergent_h() const { return {0.0, h_max_}; }

double Formula::spectral_radius(double h) const {
  if (!std::isfinite(h)) throw InvalidArgument("h = " + std::to_string(h) + ": must be finite");
  // Roots of z^s − Σ a_j z^{s−1−j}, a_0 = c_0 − h, a_j = c_j: eigenvalues of
  // the companion matrix.
  const int s = steps();
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(s, s);
  for (int j = 0; j < s; ++j) C(0, j) = c_[j];
  C(0, 0) -= h;
  for (int i = 1; i < s; ++i) C(i, i - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(C, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace taylorik

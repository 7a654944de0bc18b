#include "taylorik/formula.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "format.hpp"
#include "taylorik/errors.hpp"

namespace taylorik {

namespace {
// The Taylor conditions and Σ c_j = 1 are checked to this, relative to the
// size of their terms: see Formula::order().
constexpr double kConditionTolerance = 1e-10;

std::vector<double> values(const std::vector<Rational>& c) {
  std::vector<double> v;
  for (const Rational& r : c) v.push_back(r.value());
  return v;
}

void check_rationals(const std::string& name, const std::vector<Rational>& c, Rational b) {
  for (const Rational& r : c) {
    if (r.den <= 0) throw InvalidArgument("formula '" + name + "': a rational's denominator must be > 0");
  }
  if (b.den <= 0) throw InvalidArgument("formula '" + name + "': b's denominator must be > 0");
}
}  // namespace

Formula::Formula(std::string name, const std::vector<Rational>& c, Rational b)
    : Formula((check_rationals(name, c, b), name), values(c), b.value()) {
  exact_c_ = c;
  exact_b_ = b;
}

Formula::Formula(std::string name, std::vector<double> c, double b)
    : name_(std::move(name)), c_(std::move(c)), b_(b), h_max_(0.0) {
  if (c_.empty() || c_.size() > kMaxSteps) {
    throw InvalidArgument("formula '" + name_ + "': c has " + std::to_string(c_.size()) +
                          " entries; accepted are 1 to " + std::to_string(kMaxSteps));
  }
  double sum = 0.0, size = 0.0;
  for (std::size_t j = 0; j < c_.size(); ++j) {
    if (!std::isfinite(c_[j])) {
      throw InvalidArgument("formula '" + name_ + "': c[" + std::to_string(j) + "] = " + detail::str(c_[j]) +
                            " must be finite");
    }
    sum += c_[j];
    size += std::abs(c_[j]);
  }
  if (!std::isfinite(b_))
    throw InvalidArgument("formula '" + name_ + "': b = " + detail::str(b_) + " must be finite");
  if (std::abs(sum - 1.0) > kConditionTolerance * size) {
    throw InvalidArgument("formula '" + name_ + "': the coefficients c must sum to 1 (they sum to " +
                          detail::str(sum, 17) + "), else q = const is not a fixed point");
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
// solves ~700 companion eigenproblems, a cost comparable to a whole short plan
// (benchmarks/README.md), and every PlanOptions starts from taylor().
Formula Formula::euler() {
  static const Formula f("euler", std::vector<Rational>{{1, 1}}, Rational{1, 1});
  return f;
}

Formula Formula::taylor() {
  static const Formula f("taylor", std::vector<Rational>{{5, 24}, {1, 2}, {1, 4}, {1, 6}, {-1, 8}},
                         Rational{2, 1});
  return f;
}

namespace {
// Formulas beyond the paper's, exact. taylor5: 7 instants, order 5, h in
// (0, 1/3), found by hand from the conditions (its two free coefficients
// rounded to 1/96). taylor6 and taylor7: from
// taylorik.formulas.design(9, 6, "radius") and design(12, 7, "radius")
// (seed 0), which solve the conditions exactly and round the free
// coefficients to a common denominator;
// `taylorik formulas --design 12 7 --objective radius` reruns it. taylor7
// takes 12 past values, not the 11 that suffice (design(11, 7)): at its
// recommended h = 0.45 its error enters the asymptotic range at a σ about
// √2 larger, so its order shows above the rounding floor (fitted slopes
// 6.88-6.93 on the five arms against 6.74-6.85, docs/formulas.md).
const Formula& taylor5() {
  static const Formula f("taylor5",
                         std::vector<Rational>{{-7, 12}, {103, 96}, {47, 48}, {-17, 48}, {-11, 48}, {11, 96}},
                         Rational{21, 8});
  return f;
}

const Formula& taylor6() {
  static const Formula f("taylor6",
                         std::vector<Rational>{{-5429, 9216},
                                               {661, 768},
                                               {3617, 3072},
                                               {91, 4608},
                                               {-251, 384},
                                               {-1, 96},
                                               {257, 1024},
                                               {-17, 512},
                                               {-23, 1024}},
                         Rational{2075, 768});
  return f;
}

const Formula& taylor7() {
  static const Formula f("taylor7",
                         std::vector<Rational>{{-235911399, 335544320},
                                               {12515955, 16777216},
                                               {51404725, 33554432},
                                               {134273, 786432},
                                               {-60404073, 67108864},
                                               {-32264669, 83886080},
                                               {51865355, 100663296},
                                               {4861455, 16777216},
                                               {-1063881, 4194304},
                                               {-674381, 8388608},
                                               {653235, 8388608},
                                               {-163935, 16777216}},
                         Rational{47596531, 16777216});
  return f;
}
}  // namespace

std::vector<std::string> Formula::names() { return {"euler", "taylor", "taylor5", "taylor6", "taylor7"}; }

Formula Formula::by_name(const std::string& name) {
  if (name == "euler") return euler();
  if (name == "taylor") return taylor();
  if (name == "taylor5") return taylor5();
  if (name == "taylor6") return taylor6();
  if (name == "taylor7") return taylor7();
  std::string known;
  for (const std::string& n : names()) known += (known.empty() ? "'" : ", '") + n + "'";
  throw InvalidArgument("formula '" + name + "' is unknown; the built-in ones are " + known);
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
    if (std::abs(rhs - 1.0) > kConditionTolerance * scale || r > 2 * static_cast<int>(c_.size()) + 2)
      return r;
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

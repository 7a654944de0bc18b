// A discrete scheme as data: q_{k+1} = Σ_j c_j q_{k-j} + J⁺(q_k)(b σ ṗ_k − h e_k).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace taylorik {

/// An exact coefficient num/den (den > 0), for formulas whose coefficients are rational.
struct Rational {
  std::int64_t num;
  std::int64_t den;
  double value() const { return double(num) / double(den); }  // correctly rounded for |num|, den < 2⁵³
};

/// An s-step difference formula used to discretise the pseudo-inverse scheme
/// (paper Eq. 4). Euler (Eq. 6) has c = (1), b = 1; Taylor (Eq. 8) has
/// c = (5/24, 1/2, 1/4, 1/6, −1/8), b = 2.
class Formula {
 public:
  /// Most past values a formula may use (its admissible h is found numerically).
  static constexpr std::size_t kMaxSteps = 16;

  /// \param[in] name short name ("euler", "taylor", or a user's own)
  /// \param[in] c    coefficients c_0 … c_{s−1} of q_k … q_{k−s+1}
  /// \param[in] b    weight of σ ṗ_k
  /// \throws InvalidArgument if c has not 1 … kMaxSteps entries, an entry is not
  ///         finite, or Σ c_j differs from 1 by more than rounding
  Formula(std::string name, std::vector<double> c, double b);
  /// The same from exact rationals, which the formula keeps (see exact_c()).
  Formula(std::string name, const std::vector<Rational>& c, Rational b);

  static Formula euler();   ///< paper Eq. 6
  static Formula taylor();  ///< paper Eq. 8
  /// The built-in formula of that name (see names()).
  static Formula by_name(const std::string& name);
  /// Names of the built-in formulas, by order: euler, taylor, taylor5, taylor6, taylor7.
  static std::vector<std::string> names();

  const std::string& name() const { return name_; }
  const std::vector<double>& c() const { return c_; }
  double b() const { return b_; }
  /// The coefficients as exact rationals, when the formula was made from them.
  const std::optional<std::vector<Rational>>& exact_c() const { return exact_c_; }
  const std::optional<Rational>& exact_b() const { return exact_b_; }
  /// Number of past values the recurrence uses (s); the first s−1 steps are Euler (Eq. 9).
  int steps() const { return static_cast<int>(c_.size()); }

  /// Order p of the tracking error O(σ^p): the number of Taylor conditions
  /// Σ c_j = 1, b − Σ j c_j = 1, Σ c_j (−j)^r = 1 (r = 2, 3, …) met in a row,
  /// each to 1e-10 relative to the size of its terms (coefficients typed to 12
  /// digits meet a condition to about 1e-12; one missed by 1e-10 adds an error
  /// term 1e-10 σ^r, far below the next order's).
  int order() const;

  /// The open interval (0, h_max) of step lengths h for which every root of the
  /// error polynomial z^s − Σ_j (c_j − h[j=0]) z^{s−1−j} lies inside the unit
  /// circle. Euler: (0, 2); Taylor: (0, 2/3).
  std::pair<double, double> convergent_h() const;

  /// Largest root modulus of the error polynomial at step length h.
  double spectral_radius(double h) const;

 private:
  std::string name_;
  std::vector<double> c_;
  double b_;
  double h_max_;
  std::optional<std::vector<Rational>> exact_c_;
  std::optional<Rational> exact_b_;
};

}  // namespace taylorik

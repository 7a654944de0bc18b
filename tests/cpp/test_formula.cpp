#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "taylorik/errors.hpp"
#include "taylorik/formula.hpp"

using taylorik::Formula;

namespace {
// Σ c_j (−j)^r + b[r = 1], which must equal 1 for the σ^r term of the expansion
// of q(t+σ) = Σ c_j q(t−jσ) + bσ q'(t) to vanish.
double taylor_condition(const Formula& f, int r) {
  double s = (r == 1) ? f.b() : 0.0;
  for (int j = 0; j < f.steps(); ++j) s += f.c()[j] * std::pow(-double(j), r);
  return s;
}
}  // namespace

TEST(Formula, EulerMeetsConditionsOfOrderTwo) {
  const Formula f = Formula::euler();
  EXPECT_EQ(f.steps(), 1);
  EXPECT_DOUBLE_EQ(taylor_condition(f, 0), 1.0);
  EXPECT_DOUBLE_EQ(taylor_condition(f, 1), 1.0);
  EXPECT_NE(taylor_condition(f, 2), 1.0);
  EXPECT_EQ(f.order(), 2);
}

TEST(Formula, TaylorMeetsConditionsOfOrderFour) {
  const Formula f = Formula::taylor();
  EXPECT_EQ(f.steps(), 5);
  EXPECT_DOUBLE_EQ(f.b(), 2.0);
  // Exact rationals summed in double: equal to rounding (a few ulp).
  for (int r = 0; r < 4; ++r) EXPECT_NEAR(taylor_condition(f, r), 1.0, 1e-14) << "r = " << r;
  EXPECT_NEAR(taylor_condition(f, 4), -14.0, 1e-12);  // Σ c_j j⁴ = −14: the O(σ⁴) term remains
  EXPECT_EQ(f.order(), 4);
}

TEST(Formula, ConvergenceIntervalsAreThePapers) {
  // Bisection to 60 halvings of a 1e-3 bracket: far below 1e-12.
  EXPECT_NEAR(Formula::euler().convergent_h().second, 2.0, 1e-12);
  EXPECT_NEAR(Formula::taylor().convergent_h().second, 2.0 / 3.0, 1e-12);
  // Paper Eq. 10: at h = 0 the error polynomial is the characteristic one, root 1 on the circle.
  EXPECT_NEAR(Formula::taylor().spectral_radius(0.0), 1.0, 1e-9);
  EXPECT_LT(Formula::taylor().spectral_radius(0.3), 1.0);
  EXPECT_GT(Formula::taylor().spectral_radius(0.7), 1.0);
}

TEST(Formula, RejectsInconsistentAndUnknown) {
  EXPECT_THROW(Formula("bad", {0.5, 0.4}, 1.0), taylorik::InvalidArgument);
  EXPECT_THROW(Formula("empty", {}, 1.0), taylorik::InvalidArgument);
  EXPECT_THROW(Formula::by_name("rk4"), taylorik::InvalidArgument);
  EXPECT_EQ(Formula::by_name("taylor").name(), "taylor");
}

TEST(Formula, RoundingInTheCoefficientsIsNotAnError) {
  // c summing to 1 − 1e-16 (one ulp): the sum check is relative to Σ|c_j|.
  EXPECT_NO_THROW(Formula("ulp", {1.0 - 1e-16}, 1.0));
  // Taylor's coefficients typed to 12 digits meet its four conditions to ~1e-12:
  // still order 4 (the check is 1e-10 relative to the terms' size).
  const std::vector<double> c{0.208333333333, 0.5, 0.25, 0.166666666667, -0.125};
  EXPECT_EQ(Formula("typed", c, 2.0).order(), 4);
  // A sum off by 1e-6 is not rounding: refused, and the message shows the digits.
  try {
    Formula("off", {0.5, 0.5 + 1e-6}, 1.0);
    FAIL() << "no exception";
  } catch (const taylorik::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("1.000001"), std::string::npos) << e.what();
  }
}

TEST(Formula, ExactCoefficientsAreKeptAndRoundedOnce) {
  using taylorik::Rational;
  const Formula f = Formula::taylor();
  ASSERT_TRUE(f.exact_c().has_value());
  EXPECT_EQ((*f.exact_c())[0].num, 5);
  EXPECT_EQ((*f.exact_c())[0].den, 24);
  EXPECT_EQ(f.c()[0], 5.0 / 24);  // num/den in double: the correctly rounded value
  EXPECT_FALSE(Formula("plain", {1.0}, 1.0).exact_c().has_value());
  EXPECT_THROW(Formula("zero den", std::vector<Rational>{{1, 0}}, Rational{1, 1}), taylorik::InvalidArgument);
}

TEST(Formula, EveryBuiltInHasItsOrderAndAConvergentInterval) {
  for (const std::string& name : Formula::names()) {
    const Formula f = Formula::by_name(name);
    EXPECT_EQ(f.name(), name);
    EXPECT_GT(f.convergent_h().second, 0.0) << name;
    EXPECT_LT(f.spectral_radius(0.5 * f.convergent_h().second), 1.0) << name;
  }
  EXPECT_EQ(Formula::by_name("taylor5").order(), 5);
  EXPECT_EQ(Formula::by_name("taylor5").steps(), 6);
  // its h interval is (0, 1/3): the bisection resolves the edge to rounding
  EXPECT_NEAR(Formula::by_name("taylor5").convergent_h().second, 1.0 / 3.0, 1e-12);
}

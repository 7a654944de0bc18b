#include <gtest/gtest.h>

#include <cmath>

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

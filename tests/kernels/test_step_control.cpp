// The step-size factor: its power in single precision against the double one.
#include <gtest/gtest.h>

#include <cmath>

#include "kernels/step_control.hpp"

namespace odeatlas {
namespace {

TEST(StepControl, SinglePrecisionPowerIsWithinFloatRoundingOfPow) {
  // Over the norms a controller meets (a rejected step's to a tiny accepted one's), for the
  // exponents of the shipped pairs' error orders: -1/5 (order 4) and -1/6 (order 5).
  for (float p : {-1.0f / 5, -1.0f / 6}) {
    double worst = 0;
    for (int i = 0; i <= 6000; ++i) {
      const double x = std::pow(10.0, -30.0 + 36.0 * i / 6000.0);
      const double exact = std::pow(x, static_cast<double>(p));
      worst = std::fmax(worst, std::fabs(single_precision_power(x, p) - exact) / exact);
    }
    EXPECT_LT(worst, 1e-6) << "p = " << p;
  }
  // The ends: 0 (an exact step) and +inf grow and shrink as far as the clamps allow.
  EXPECT_EQ(single_precision_power(0.0, -0.2f), HUGE_VAL);
  EXPECT_EQ(single_precision_power(HUGE_VAL, -0.2f), 0.0);
  EXPECT_EQ(single_precision_power(1e-300, -0.2f), HUGE_VAL);  // below float's range: as 0
}

TEST(StepControl, TheFactorInSingleIsTheDoubleOneToAMillionth) {
  StepControl single, exact;
  exact.double_precision_factor = true;
  for (double norm : {1e-12, 1e-6, 0.01, 0.3, 0.99, 1.0, 1.5, 7.0, 1e3}) {
    for (bool accepted : {true, false}) {
      const double a = step_factor<4>(norm, accepted, single), b = step_factor<4>(norm, accepted, exact);
      EXPECT_NEAR(a, b, 1e-6 * b) << norm;
      EXPECT_GE(a, single.min_growth);
      EXPECT_LE(a, accepted ? single.max_growth : 1.0);
    }
  }
  // The double form is the one before 2026-12-22: 0.9 exp(-log(norm) / 5), clamped.
  EXPECT_EQ(step_factor<4>(0.3, true, exact), 0.9 * std::exp(std::log(0.3) * (-1.0 / 5)));
  EXPECT_EQ(step_factor<4>(0.0, true, single), single.max_growth);
  EXPECT_EQ(step_factor<4>(1e30, false, single), single.min_growth);
}

}  // namespace
}  // namespace odeatlas

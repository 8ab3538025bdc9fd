// The cheaper function forms of kernels/fast_math.hpp against long-double references.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "kernels/fast_math.hpp"

namespace odeatlas {
namespace {

constexpr long double pi_l = 3.141592653589793238462643383279502884L;

TEST(FastMath, SinCosPiOnTheHostIsSincosOfPiX) {
  // The host form is sincos(M_PI * x): its error is the rounding of the phase pi x, a few ulps
  // of pi |x| (6e-12 at the 10^4th forcing period, far below the solver's 1e-10). An exact
  // reduction (x - 2 rint(x / 2)) was tried: 4-13 % slower on the CPU benchmark, so it stays out.
  for (int i = 0; i <= 200000; ++i) {
    const double x = -40.0 + (20480.0 + 40.0) * i / 200000.0 + 1e-7 * (i % 7);
    double s, c;
    sincos_pi(x, s, c);
    const long double xr = std::fmod(static_cast<long double>(x), 2.0L);  // exact; pi xr then to 1e-19
    const double bound = 2e-16 + 3 * std::numeric_limits<double>::epsilon() * M_PI * std::fabs(x);
    ASSERT_NEAR(s, static_cast<double>(std::sin(pi_l * xr)), bound) << "x = " << x;
    ASSERT_NEAR(c, static_cast<double>(std::cos(pi_l * xr)), bound) << "x = " << x;
  }
  double s, c;
  sincos_pi(NAN, s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
}

TEST(FastMath, PositivePowerMatchesPowOverTheBubbleRange) {
  // rx = R_E / R of a Keller-Miksis bubble (1e-2 .. 1e2) to the 3 gamma of air and of argon.
  double worst = 0.0;
  for (double p : {4.2, 5.0, 3.0}) {
    for (int i = 0; i <= 4000; ++i) {
      const double x = std::pow(10.0, -2.0 + 4.0 * i / 4000.0);
      const long double ref = std::pow(static_cast<long double>(x), static_cast<long double>(p));
      worst = std::fmax(worst, static_cast<double>(std::fabs(positive_power(x, p) - ref) / ref));
    }
  }
  EXPECT_LT(worst, 2e-14);  // exp(p log x) amplifies log's rounding by p |log x| (about 40 here)
}

}  // namespace
}  // namespace odeatlas

// The continuous extensions' local order: DOPRI5's own is fourth order (local error h^5),
// the cubic Hermite interpolant used for the other methods third order (local error h^4).
#include <gtest/gtest.h>

#include <cmath>

#include "kernels/continuous_extension.hpp"
#include "models/harmonic.hpp"
#include "tests/kernels/test_support.hpp"

namespace odeatlas {
namespace {

/// Largest error of the extension of one step of size h from (1, 0) at theta in (0, 1).
template <class Method>
double interpolation_error(double h) {
  const double omega = 1.0;
  const models::Harmonic m(&omega);
  Vec<2> y0{{1.0, 0.0}}, y1, err, f1;
  Stages<Method, 2> st;
  m.rhs(0.0, y0, st.k[0]);
  const Vec<2> f0 = st.k[0];
  rk_attempt<Method>(m, 0.0, y0, h, st, y1, err);
  m.rhs(h, y1, f1);
  const ContinuousExtension<Method, 2> ext{y0, y1, f0, f1, st, h};
  double worst = 0;
  for (double theta : {0.2, 0.5, 0.7}) {
    Vec<2> y;
    ext.eval(theta, y);
    const double t = theta * h;
    worst = std::max({worst, std::fabs(y[0] - std::cos(t)), std::fabs(y[1] + std::sin(t))});
  }
  return worst;
}

TEST(ContinuousExtension, DormandPrinceDenseOutputIsFourthOrder) {
  const double e1 = interpolation_error<DormandPrince54>(0.2), e2 = interpolation_error<DormandPrince54>(0.1);
  EXPECT_NEAR(std::log2(e1 / e2), 5.0, 0.3) << e1 << " " << e2;
}

TEST(ContinuousExtension, HermiteInterpolantIsThirdOrder) {
  const double e1 = interpolation_error<CashKarp45>(0.2), e2 = interpolation_error<CashKarp45>(0.1);
  EXPECT_NEAR(std::log2(e1 / e2), 4.0, 0.3) << e1 << " " << e2;
}

TEST(ContinuousExtension, MatchesTheStepAtBothEnds) {
  const double omega = 2.0;
  const models::Harmonic m(&omega);
  Vec<2> y0{{0.3, -0.7}}, y1, err, f1;
  Stages<DormandPrince54, 2> st;
  m.rhs(0.0, y0, st.k[0]);
  const Vec<2> f0 = st.k[0];
  rk_attempt<DormandPrince54>(m, 0.0, y0, 0.1, st, y1, err);
  m.rhs(0.1, y1, f1);
  const ContinuousExtension<DormandPrince54, 2> ext{y0, y1, f0, f1, st, 0.1};
  Vec<2> a, b;
  ext.eval(0.0, a);
  ext.eval(1.0, b);
  for (int i = 0; i < 2; ++i) {
    EXPECT_DOUBLE_EQ(a[i], y0[i]);
    EXPECT_NEAR(b[i], y1[i], 1e-16);
  }
}

}  // namespace
}  // namespace odeatlas

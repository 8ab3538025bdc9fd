// The variational run's tangent vector, rescaled at step ends (Tangent::normalize), on linear
// systems whose growth is known exactly: log|w| + L follows the exponent through many
// rescalings, |w| stays bounded, and the direction of w is the dominant eigenvector's.
#include <gtest/gtest.h>

#include <cmath>

#include "kernels/tangent.hpp"
#include "tests/kernels/test_support.hpp"

namespace odeatlas::testing {
namespace {

/// x' = a x, y' = b y: w grows like exp(max(a, b) t) and turns to the faster axis.
struct TwoRates {
  static constexpr const char* name = "two_rates";
  static constexpr int dimension = 2;
  static constexpr ParameterSpec parameters[] = {{"a", 0.0, "1", "rate of x"}, {"b", 0.0, "1", "rate of y"}};
  double a, b;
  ODEATLAS_HD explicit TwoRates(const double* p) : a(p[0]), b(p[1]) {}
  template <class S>
  ODEATLAS_HD void rhs(double, const Vec<2, S>& y, Vec<2, S>& dy) const {
    dy[0] = a * y[0];
    dy[1] = b * y[1];
  }
};

using T = Tangent<TwoRates>;

/// From (x, y) = (1, 1) and w = (1, 1) / sqrt 2 to t_end, dopri5 at 1e-11, every step logged.
Run<T, DormandPrince54> grow(double a, double b, double t_end) {
  Protocol p;
  p.t_end = t_end;
  const double w = 1 / std::sqrt(2.0);
  return run<DormandPrince54, T>({a, b}, {1.0, 1.0, w, w, 0.0}, p, tolerances<5>(1e-11, 1e-11), true);
}

TEST(Tangent, HasNoEventsButRenormalisesAtStepEnds) {
  static_assert(event_count_v<T> == 0, "renormalisation is no event surface");
  static_assert(has_step_normalization_v<T>, "the tangent renormalises after accepted steps");
  static_assert(!has_step_normalization_v<TwoRates>, "plain models do not");
}

TEST(Tangent, GrowthThroughManyRescalingsIsTheExponent) {
  // Over t = 100: |w|^2 grows by e^400 (about 21 rescalings past 1e8) or shrinks by e^-200 (10).
  for (const double a : {2.0, -2.0}) {
    const auto r = grow(a, 0.5 * a, 100.0);
    ASSERT_EQ(r.state.status, Status::completed) << a;
    int rescalings = 0;
    double previous_l = 0;
    for (const Row& row : r.log.of_kind(trace_step)) {
      const double n2 = row.y[2] * row.y[2] + row.y[3] * row.y[3];
      EXPECT_LE(n2, 1e8 * 1.5) << "t = " << row.t;  // at most one step past the bound
      EXPECT_GE(n2, 1e-8 / 1.5) << "t = " << row.t;
      if (row.y[4] != previous_l) ++rescalings;
      previous_l = row.y[4];
    }
    // Exactly: w(t) = (e^(a t), e^(b t)) / sqrt 2, so |w|^2 passes a factor 1e8 every
    // log(1e8) / (2 |dominant rate|).
    const double t = r.state.t;
    const double b = 0.5 * a;
    const double dominant = a > b ? a : b, other = a > b ? b : a;
    EXPECT_NEAR(rescalings, 2 * std::fabs(dominant) * t / std::log(1e8), 1.0) << a;
    const double exact = dominant * t + 0.5 * std::log1p(std::exp(2 * (other - dominant) * t)) - 0.5 * std::log(2.0);
    EXPECT_NEAR(T::log_growth(r.state.y), exact, 1e-8 * std::fabs(exact)) << a;
    // The direction: the dominant axis (y for a = -2, b = -1; x for a = 2, b = 1).
    const double n = std::sqrt(T::norm2(r.state.y));
    EXPECT_NEAR(std::fabs(r.state.y[a > b ? 2 : 3]) / n, 1.0, 1e-12) << a;
  }
}

TEST(Tangent, ARescaledStepKeepsItsDerivative) {
  // normalize scales f with w (w' = J w is linear): f stays the right-hand side of the new state.
  const double p[2] = {3.0, -1.0};
  const T m(p);
  Vec<5> y, f, f_exact;
  const double v[5] = {0.7, -0.2, 2e4, -3e4, 1.5};
  for (int i = 0; i < 5; ++i) y[i] = v[i];
  m.rhs(0.0, y, f);
  m.normalize(y, f);
  EXPECT_NEAR(T::norm2(y), 1.0, 1e-15);
  EXPECT_NEAR(T::log_growth(y), 0.5 * std::log(4e8 + 9e8) + 1.5, 1e-13);
  m.rhs(0.0, y, f_exact);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(f[i], f_exact[i], 1e-15 * (1 + std::fabs(f_exact[i]))) << i;
}

TEST(Tangent, DecayTowardsZeroKeepsTheExponentAccurate) {
  // A state that decays far below atol (x' = -x, y' = -3 y from (1, 1) over t = 40: e^-40) gives
  // the state's components nothing to control: w's own share of the error norm keeps the
  // exponent -1 (a norm over the state alone gave log|w| = -28.3 here: docs/performance.md).
  const auto r = grow(-1.0, -3.0, 40.0);
  ASSERT_EQ(r.state.status, Status::completed);
  const double t = r.state.t;
  const double exact = -t + 0.5 * std::log1p(std::exp(-4 * t)) - 0.5 * std::log(2.0);
  EXPECT_NEAR(T::log_growth(r.state.y), exact, 1e-8 * std::fabs(exact));  // 2e-9 measured
}

}  // namespace
}  // namespace odeatlas::testing

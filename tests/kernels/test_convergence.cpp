// Observed orders of convergence against the harmonic oscillator's exact solution, and the
// response of the adaptive error to the tolerance.
#include <gtest/gtest.h>

#include <cmath>

#include "models/harmonic.hpp"
#include "models/lorenz.hpp"
#include "tests/kernels/test_support.hpp"

namespace odeatlas {
namespace {

using testing::run;
using testing::tolerances;

/// Max-norm global error at t = 5 of y = (cos t, -sin t) with fixed steps 5 / steps.
template <class Method>
double fixed_step_error(int steps) {
  Protocol p;
  p.t_end = 5.0;
  auto cfg = tolerances<2>(1, 1);
  cfg.fixed_step = 5.0 / steps;
  const auto r = run<Method, models::Harmonic>({1.0}, {1.0, 0.0}, p, cfg);
  EXPECT_EQ(r.state.status, Status::completed);
  EXPECT_EQ(r.state.accepted, steps);
  return std::max(std::fabs(r.state.y[0] - std::cos(5.0)), std::fabs(r.state.y[1] + std::sin(5.0)));
}

template <class Method>
void expect_order(double order) {
  const double e1 = fixed_step_error<Method>(50), e2 = fixed_step_error<Method>(100), e3 = fixed_step_error<Method>(200);
  EXPECT_NEAR(std::log2(e1 / e2), order, 0.2) << Method::name << " errors " << e1 << " " << e2;
  EXPECT_NEAR(std::log2(e2 / e3), order, 0.2) << Method::name << " errors " << e2 << " " << e3;
}

TEST(Convergence, Rk4IsFourthOrder) { expect_order<Rk4>(4); }
TEST(Convergence, CashKarpIsFifthOrder) { expect_order<CashKarp45>(5); }
TEST(Convergence, DormandPrinceIsFifthOrder) { expect_order<DormandPrince54>(5); }

template <class Method>
void expect_error_follows_tolerance() {
  Protocol p;
  p.t_end = 20.0;
  double previous = 0;
  for (double tol : {1e-5, 1e-7, 1e-9, 1e-11}) {
    const auto r = run<Method, models::Harmonic>({1.0}, {1.0, 0.0}, p, tolerances<2>(tol, tol));
    ASSERT_EQ(r.state.status, Status::completed);
    const double err = std::max(std::fabs(r.state.y[0] - std::cos(20.0)), std::fabs(r.state.y[1] + std::sin(20.0)));
    EXPECT_LT(err, 200 * tol) << Method::name << " tol " << tol;
    if (previous > 0) {
      // Global error ~ tol^(p/(p+1)): a 100-fold tighter tolerance gains 10x to 1000x.
      EXPECT_GT(previous / err, 10.0) << Method::name << " tol " << tol;
      EXPECT_LT(previous / err, 1000.0) << Method::name << " tol " << tol;
    }
    previous = err;
  }
}

TEST(Convergence, CashKarpErrorFollowsTolerance) { expect_error_follows_tolerance<CashKarp45>(); }
TEST(Convergence, DormandPrinceErrorFollowsTolerance) { expect_error_follows_tolerance<DormandPrince54>(); }

TEST(Convergence, PerComponentTolerancesAreHonoured) {
  // A loose tolerance on y2 alone must not loosen y1: compare with a uniform tight run.
  Protocol p;
  p.t_end = 10.0;
  auto mixed = tolerances<2>(1e-10, 1e-10);
  mixed.tolerances.rtol[1] = 1e-4;
  mixed.tolerances.atol[1] = 1e-4;
  const auto tight = run<CashKarp45, models::Harmonic>({1.0}, {1.0, 0.0}, p, tolerances<2>(1e-10, 1e-10));
  const auto loose = run<CashKarp45, models::Harmonic>({1.0}, {1.0, 0.0}, p, tolerances<2>(1e-4, 1e-4));
  const auto mix = run<CashKarp45, models::Harmonic>({1.0}, {1.0, 0.0}, p, mixed);
  // y1's tight tolerance decides the steps, so y1 keeps its accuracy.
  EXPECT_GT(mix.state.accepted, 0.7 * tight.state.accepted);
  EXPECT_GT(tight.state.accepted, 5 * loose.state.accepted);
  EXPECT_LT(std::fabs(mix.state.y[0] - std::cos(10.0)), 1e-8);
  EXPECT_GT(std::fabs(loose.state.y[0] - std::cos(10.0)), 1e-7);
}

TEST(Convergence, LorenzAgreesAcrossMethodsAtTightTolerance) {
  // Independent check on a nonlinear system: RKCK45 at 1e-11 against DOPRI5 at 1e-13 (t = 2,
  // before chaos amplifies the tolerance beyond it).
  Protocol p;
  p.t_end = 2.0;
  const std::vector<double> params{10.0, 28.0, 8.0 / 3.0}, y0{1.0, 1.0, 1.0};
  const auto ref = run<DormandPrince54, models::Lorenz>(params, y0, p, tolerances<3>(1e-13, 1e-13));
  const auto ck = run<CashKarp45, models::Lorenz>(params, y0, p, tolerances<3>(1e-11, 1e-11));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(ck.state.y[i], ref.state.y[i], 1e-7 * std::max(1.0, std::fabs(ref.state.y[i])));
}

}  // namespace
}  // namespace odeatlas

// Every way a problem can end, each provoked on purpose; none hangs or crashes.
#include <gtest/gtest.h>

#include <cmath>

#include "models/harmonic.hpp"
#include "models/lorenz.hpp"
#include "tests/kernels/test_support.hpp"

namespace odeatlas {
namespace {

using testing::Blowup;
using testing::NanBeyondOne;
using testing::run;
using testing::tolerances;

TEST(Status, FiniteTimeBlowUpIsStepUnderflow) {
  Protocol p;
  p.t_end = 2.0;  // y' = y^2 from 1 blows up at t = 1
  const auto r = run<CashKarp45, Blowup>({0.0}, {1.0}, p, tolerances<1>(1e-8, 1e-8));
  EXPECT_EQ(r.state.status, Status::step_underflow);
  EXPECT_NEAR(r.state.t, 1.0, 1e-3);
}

TEST(Status, FixedStepsThroughABlowUpAreNonFinite) {
  Protocol p;
  p.t_end = 3.0;
  auto cfg = tolerances<1>(1e-8, 1e-8);
  cfg.fixed_step = 0.1;
  const auto r = run<Rk4, Blowup>({0.0}, {1.0}, p, cfg);
  EXPECT_EQ(r.state.status, Status::non_finite);
  EXPECT_LT(r.state.t, 2.0);
}

TEST(Status, NanRightHandSideIsNonFinite) {
  Protocol p;
  p.t_end = 2.0;
  const auto r = run<DormandPrince54, NanBeyondOne>({0.0}, {0.0}, p, tolerances<1>(1e-8, 1e-8));
  EXPECT_EQ(r.state.status, Status::non_finite);
  EXPECT_NEAR(r.state.t, 1.0, 1e-6);
}

TEST(Status, NonFiniteInitialStateIsNonFinite) {
  Protocol p;
  const auto r = run<CashKarp45, models::Harmonic>({1.0}, {NAN, 0.0}, p, tolerances<2>(1e-8, 1e-8));
  EXPECT_EQ(r.state.status, Status::non_finite);
}

TEST(Status, StepBudgetIsMaxSteps) {
  Protocol p;
  p.t_end = 100.0;
  auto cfg = tolerances<3>(1e-10, 1e-10);
  cfg.max_steps = 500;
  const auto r = run<CashKarp45, models::Lorenz>({10, 28, 8.0 / 3}, {1, 1, 1}, p, cfg);
  EXPECT_EQ(r.state.status, Status::max_steps);
  EXPECT_EQ(r.state.attempts, 500);
}

TEST(Status, StatusNamesAreDistinct) {
  for (int a = -1; a < status_count; ++a)
    for (int b = a + 1; b < status_count; ++b)
      EXPECT_STRNE(status_name(static_cast<Status>(a)), status_name(static_cast<Status>(b)));
}

}  // namespace
}  // namespace odeatlas

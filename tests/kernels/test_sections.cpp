// Stroboscopic sections land exactly on t0 + k T, skip the transient, and the step size
// carries over from one integration phase to the next.
#include <gtest/gtest.h>

#include <cmath>

#include "models/duffing.hpp"
#include "models/harmonic.hpp"
#include "tests/kernels/test_support.hpp"

namespace odeatlas {
namespace {

using testing::run;
using testing::tolerances;

constexpr double pi = 3.14159265358979323846;

TEST(Sections, SamplesLandExactlyOnThePeriod) {
  Protocol p;
  p.t0 = 0.5;
  p.section_period = 2 * pi;
  p.transient_periods = 2;
  p.recorded_periods = 4;
  p.t_end = p.section_time(6);
  const auto r = run<CashKarp45, models::Harmonic>({1.0}, {1.0, 0.0}, p, tolerances<2>(1e-11, 1e-11));
  EXPECT_EQ(r.state.status, Status::completed);
  const auto samples = r.log.of_kind(trace_section);
  ASSERT_EQ(samples.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(samples[k].t, p.section_time(3 + k));  // bit for bit
    EXPECT_NEAR(samples[k].y[0], 1.0, 1e-9);          // the orbit returns to its start
    EXPECT_NEAR(samples[k].y[1], 0.0, 1e-9);
  }
  EXPECT_EQ(r.state.t, p.t_end);
}

TEST(Sections, DuffingPeriodOneOrbitRepeats) {
  // Weakly forced, damped Duffing settles on a period-1 orbit: after the transient,
  // consecutive section points agree; checked against a tighter DOPRI5 run.
  Protocol p;
  p.section_period = 2 * pi;
  p.transient_periods = 60;
  p.recorded_periods = 3;
  p.t_end = p.section_time(63);
  const std::vector<double> params{0.3, 1.0, 0.1, 1.0};
  const auto r = run<CashKarp45, models::Duffing>(params, {0.0, 0.0}, p, tolerances<2>(1e-10, 1e-10));
  const auto ref = run<DormandPrince54, models::Duffing>(params, {0.0, 0.0}, p, tolerances<2>(1e-13, 1e-13));
  const auto s = r.log.of_kind(trace_section), sr = ref.log.of_kind(trace_section);
  ASSERT_EQ(s.size(), 3u);
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(s[k].y[i], s[0].y[i], 1e-8);
      EXPECT_NEAR(s[k].y[i], sr[k].y[i], 1e-8);
    }
}

TEST(Sections, StepSizeCarriesOverBetweenPhases) {
  // Two phases, [0, 3] then [3, 6], give bit for bit what one run with a section at 3 gives,
  // and phase two starts from phase one's step, not the initial step.
  const auto cfg = tolerances<2>(1e-9, 1e-9);
  const double omega = 1.3;
  const models::Harmonic m(&omega);
  Protocol first;
  first.t_end = 3.0;
  Protocol second = first;
  second.t_end = 6.0;
  ProblemState<models::Harmonic> s;
  ObserverBase none;
  start_problem<CashKarp45>(m, s, first, cfg, Vec<2>{{1.0, 0.0}});
  integrate<CashKarp45>(m, s, first, cfg, none);
  ASSERT_EQ(s.status, Status::completed);
  EXPECT_NE(s.h, cfg.control.initial_step);
  integrate<CashKarp45>(m, s, second, cfg, none);
  ASSERT_EQ(s.status, Status::completed);

  Protocol one;
  one.section_period = 3.0;
  one.recorded_periods = 2;
  one.t_end = 6.0;
  const auto r = run<CashKarp45, models::Harmonic>({omega}, {1.0, 0.0}, one, cfg);
  EXPECT_EQ(s.t, r.state.t);
  EXPECT_EQ(s.y[0], r.state.y[0]);
  EXPECT_EQ(s.y[1], r.state.y[1]);
  EXPECT_EQ(s.accepted, r.state.accepted);
}

TEST(Sections, RunningExtremaCoverTheRecordedPartOnly) {
  // x = cos t: over the recorded part (after one transient period of 2 pi) max 1, min -1;
  // the initial overshoot-free transient is excluded by construction.
  Protocol p;
  p.section_period = 2 * pi;
  p.transient_periods = 1;
  p.recorded_periods = 2;
  p.t_end = p.section_time(3);
  const double omega = 1.0;
  const models::Harmonic m(&omega);
  const auto cfg = tolerances<2>(1e-11, 1e-11);
  ProblemState<models::Harmonic> s;
  RunningExtrema<2> ext;
  start_problem<DormandPrince54>(m, s, p, cfg, Vec<2>{{1.0, 0.0}});
  integrate<DormandPrince54>(m, s, p, cfg, ext);
  ASSERT_TRUE(ext.seen);
  // Extrema over accepted step points: within the step spacing of the true extrema.
  EXPECT_NEAR(ext.max[0], 1.0, 1e-3);
  EXPECT_NEAR(ext.min[0], -1.0, 1e-2);
  EXPECT_LE(ext.max[0], 1.0 + 1e-9);
}

}  // namespace
}  // namespace odeatlas

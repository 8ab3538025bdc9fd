// Event handling against closed-form answers: the bouncing ball's impact sequence, direction
// filtering, stop-after-N, starting on a surface, crossings inside one step, chatter.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "models/bouncing_ball.hpp"
#include "tests/kernels/test_support.hpp"

namespace odeatlas {
namespace {

using testing::LevelCrossings;
using testing::run;
using testing::tolerances;

constexpr double pi = 3.14159265358979323846;

/// Impact k (0-based) of a ball dropped from height h at rest: time and speed just before.
struct Impact {
  double t, v;
};
Impact ball_impact(int k, double g, double r, double h) {
  double v = std::sqrt(2 * g * h), t = std::sqrt(2 * h / g);
  for (int i = 0; i < k; ++i) {
    v *= r;
    t += 2 * v / g;
  }
  return {t, v};
}

template <class Method>
void expect_ball_sequence(SolverSettings<2> cfg) {
  Protocol p;
  p.t_end = HUGE_VAL;
  p.stop_event = 0;
  p.stop_count = 8;
  const auto r = run<Method, models::BouncingBall>({9.81, 0.8}, {1.0, 0.0}, p, cfg);
  EXPECT_EQ(r.state.status, Status::event_limit);
  const auto impacts = r.log.of_kind(0);
  ASSERT_EQ(impacts.size(), 8u);
  for (int k = 0; k < 8; ++k) {
    const Impact exact = ball_impact(k, 9.81, 0.8, 1.0);
    EXPECT_NEAR(impacts[k].t, exact.t, 1e-9) << Method::name << " impact " << k;
    EXPECT_NEAR(impacts[k].y[1], -exact.v, 1e-9) << Method::name << " impact " << k;
    EXPECT_NEAR(impacts[k].y[0], 0.0, 1e-9);
  }
  EXPECT_DOUBLE_EQ(r.state.t, impacts.back().t);  // stopped at the 8th impact
  EXPECT_NEAR(r.state.y[1], 0.8 * ball_impact(7, 9.81, 0.8, 1.0).v, 1e-9);  // its affect applied
}

TEST(Events, BouncingBallMatchesAnalyticSequenceRkck45) { expect_ball_sequence<CashKarp45>(tolerances<2>(1e-11, 1e-11)); }
TEST(Events, BouncingBallMatchesAnalyticSequenceDopri5) { expect_ball_sequence<DormandPrince54>(tolerances<2>(1e-11, 1e-11)); }
TEST(Events, BouncingBallMatchesAnalyticSequenceRk4) {
  auto cfg = tolerances<2>(1e-11, 1e-11);
  cfg.fixed_step = 0.05;
  expect_ball_sequence<Rk4>(cfg);
}

TEST(Events, NoSpuriousImpactAfterTheAffect) {
  // Up to just past the 5th impact there are exactly 5, though each affect leaves the ball
  // on the surface it was detected on.
  Protocol p;
  p.t_end = ball_impact(4, 9.81, 0.8, 1.0).t + 0.05;
  const auto r = run<DormandPrince54, models::BouncingBall>({9.81, 0.8}, {1.0, 0.0}, p, tolerances<2>(1e-10, 1e-10));
  EXPECT_EQ(r.state.status, Status::completed);
  EXPECT_EQ(r.state.event_count[0], 5);
  EXPECT_GT(r.state.y[0], 0.0);
}

TEST(Events, DirectionFiltering) {
  // x = cos t crosses c = 0.3 downwards at acos(c) + 2 pi k, upwards at 2 pi - acos(c) + 2 pi k.
  Protocol p;
  p.t_end = 20.0;
  const auto r = run<CashKarp45, LevelCrossings>({0.3}, {1.0, 0.0}, p, tolerances<2>(1e-12, 1e-12));
  ASSERT_EQ(r.state.status, Status::completed);
  const double a = std::acos(0.3);
  const auto down = r.log.of_kind(0), up = r.log.of_kind(1), any = r.log.of_kind(2);
  ASSERT_EQ(down.size(), 3u);  // a + 2 pi k < 20 for k = 0..2
  ASSERT_EQ(up.size(), 3u);    // 2pi - a + 2pi k, k = 0..2
  ASSERT_EQ(any.size(), 6u);
  for (std::size_t k = 0; k < down.size(); ++k) EXPECT_NEAR(down[k].t, a + 2 * pi * k, 1e-9);
  for (std::size_t k = 0; k < up.size(); ++k) EXPECT_NEAR(up[k].t, 2 * pi - a + 2 * pi * k, 1e-9);
  for (std::size_t k = 0; k < any.size(); ++k) {
    const double expected = (k % 2 == 0) ? a + pi * k : 2 * pi - a + pi * (k - 1);
    EXPECT_NEAR(any[k].t, expected, 1e-9) << k;
  }
  for (const auto& row : any) EXPECT_NEAR(row.y[0], 0.3, 1e-9);
}

TEST(Events, AnEventNotWatchedIsNeverFound) {
  // DirectionFiltering's orbit with only "up" watched: its crossings as there, none of the others.
  Protocol p;
  p.t_end = 20.0;
  SolverSettings<2> cfg = tolerances<2>(1e-12, 1e-12);
  cfg.events.watched = 1u << 1;
  const auto r = run<CashKarp45, LevelCrossings>({0.3}, {1.0, 0.0}, p, cfg);
  ASSERT_EQ(r.state.status, Status::completed);
  EXPECT_TRUE(r.log.of_kind(0).empty());
  EXPECT_TRUE(r.log.of_kind(2).empty());
  const auto up = r.log.of_kind(1);
  ASSERT_EQ(up.size(), 3u);
  for (std::size_t k = 0; k < up.size(); ++k) EXPECT_NEAR(up[k].t, 2 * pi - std::acos(0.3) + 2 * pi * k, 1e-9);
  EXPECT_EQ(r.state.event_count[0] + r.state.event_count[2], 0);
  // Nothing watched: no landing splits a step, so the steps are those of the model without events.
  cfg.events.watched = 0;
  const auto none = run<CashKarp45, LevelCrossings>({0.3}, {1.0, 0.0}, p, cfg);
  EXPECT_TRUE(none.log.of_kind(0).empty() && none.log.of_kind(1).empty() && none.log.of_kind(2).empty());
  EXPECT_LT(none.state.accepted, r.state.accepted);
  EXPECT_NEAR(none.state.y[0], std::cos(20.0), 1e-9);
}

TEST(Events, StopAfterTheNthOccurrence) {
  Protocol p;
  p.t_end = 100.0;
  p.stop_event = 1;  // "up"
  p.stop_count = 3;
  const auto r = run<DormandPrince54, LevelCrossings>({0.3}, {1.0, 0.0}, p, tolerances<2>(1e-12, 1e-12));
  EXPECT_EQ(r.state.status, Status::event_limit);
  EXPECT_EQ(r.state.event_count[1], 3);
  EXPECT_NEAR(r.state.t, 2 * pi - std::acos(0.3) + 4 * pi, 1e-9);
}

TEST(Events, StopEventNeverReachedGivesTimeLimit) {
  Protocol p;
  p.t_end = 1.0;
  p.stop_event = 0;
  p.stop_count = 1;
  const auto r = run<CashKarp45, models::BouncingBall>({9.81, 0.8}, {10.0, 0.0}, p, tolerances<2>(1e-10, 1e-10));
  EXPECT_EQ(r.state.status, Status::time_limit);
  EXPECT_EQ(r.state.event_count[0], 0);
}

TEST(Events, StartingOnTheSurfaceDoesNotFire) {
  // x = 0.3 cos t + sin t starts on x = 0.3 moving up: nothing at t = 0; it comes back down
  // through 0.3 at t = 2 atan(1 / 0.3).
  Protocol p;
  p.t_end = 3.0;
  const auto r = run<CashKarp45, LevelCrossings>({0.3}, {0.3, 1.0}, p, tolerances<2>(1e-12, 1e-12));
  const auto down = r.log.of_kind(0), up = r.log.of_kind(1), any = r.log.of_kind(2);
  ASSERT_EQ(down.size(), 1u);
  EXPECT_TRUE(up.empty());
  ASSERT_EQ(any.size(), 1u);
  EXPECT_NEAR(down[0].t, 2 * std::atan(1 / 0.3), 1e-9);
}

TEST(Events, BallStartingOnTheFloorMovingUp) {
  Protocol p;
  p.t_end = HUGE_VAL;
  p.stop_event = 0;
  p.stop_count = 1;
  const auto r = run<DormandPrince54, models::BouncingBall>({9.81, 0.8}, {0.0, 3.0}, p, tolerances<2>(1e-11, 1e-11));
  ASSERT_EQ(r.log.of_kind(0).size(), 1u);
  EXPECT_NEAR(r.log.of_kind(0)[0].t, 2 * 3.0 / 9.81, 1e-9);
  EXPECT_NEAR(r.log.of_kind(0)[0].y[1], -3.0, 1e-9);
}

TEST(Events, TangentStartDoesNotFire) {
  // x = cos t touches the level 1 at t = 0 and 2 pi without crossing it.
  Protocol p;
  p.t_end = 10.0;
  const auto r = run<CashKarp45, LevelCrossings>({1.0}, {1.0, 0.0}, p, tolerances<2>(1e-10, 1e-10));
  EXPECT_EQ(r.state.status, Status::completed);
  EXPECT_EQ(r.state.event_count[0] + r.state.event_count[1] + r.state.event_count[2], 0);
}

TEST(Events, TwoCrossingsInsideOneStepAreSeenWithoutProbes) {
  // x = cos(t - 1) exceeds 0.995 only for |t - 1| < acos(0.995) ~ 0.1; fixed steps of 0.75
  // straddle that window, so g = x - level has the same sign at every step end. The dip test
  // (the cubic of g from its Bernstein control points) finds the extremum between the ends,
  // with no interior probe; the same step with the level above the peak fires nothing.
  const double level = 0.995;
  Protocol p;
  p.t_end = 1.5;
  auto cfg = tolerances<2>(1e-10, 1e-10);
  cfg.fixed_step = 0.75;
  for (const int probes : {0, 3}) {
    cfg.events.probes = probes;
    const auto seen = run<DormandPrince54, LevelCrossings>({level}, {std::cos(1.0), std::sin(1.0)}, p, cfg);
    ASSERT_EQ(seen.state.event_count[1], 1) << probes << " probes";
    ASSERT_EQ(seen.state.event_count[0], 1) << probes << " probes";
    const auto any = seen.log.of_kind(2);
    ASSERT_EQ(any.size(), 2u) << probes << " probes";
    EXPECT_NEAR(any[0].t, 1 - std::acos(level), 2e-3);
    EXPECT_NEAR(any[1].t, 1 + std::acos(level), 2e-3);
  }
  cfg.events.probes = 0;
  const auto above = run<DormandPrince54, LevelCrossings>({1.01}, {std::cos(1.0), std::sin(1.0)}, p, cfg);
  EXPECT_EQ(above.state.event_count[2], 0);
}

TEST(Events, CubicExtremaAreTheRootsOfItsDerivative) {
  // Bernstein values of p(t) = (t - 0.3)(t - 0.6)(t - 2) + 0.01, whose extrema are the roots
  // of 3t^2 - 5.8t + 1.98; only the one inside (0, 1) is reported.
  auto p = [](double t) { return (t - 0.3) * (t - 0.6) * (t - 2) + 0.01; };
  auto dp = [](double t) { return 3 * t * t - 5.8 * t + 1.98; };
  const double b0 = p(0), b3 = p(1), b1 = b0 + dp(0) / 3, b2 = b3 - dp(1) / 3;
  double e0, e1;
  cubic_extrema(b0, b1, b2, b3, e0, e1);
  const double inside = (5.8 - std::sqrt(5.8 * 5.8 - 12 * 1.98)) / 6;
  EXPECT_NEAR(std::min(e0, e1), inside, 1e-14);
  EXPECT_EQ(std::max(e0, e1), 2.0);
  cubic_extrema(1, 2, 3, 4, e0, e1);  // a straight line: none
  EXPECT_EQ(e0, 2.0);
  EXPECT_EQ(e1, 2.0);
}

TEST(Events, ZenoImpactsEndWithChatter) {
  // r = 0.8 from h = 1: impacts accumulate at t = sqrt(2h/g) (1 + r) / (1 - r).
  Protocol p;
  p.t_end = 10.0;
  const auto r = run<DormandPrince54, models::BouncingBall>({9.81, 0.8}, {1.0, 0.0}, p, tolerances<2>(1e-11, 1e-11));
  EXPECT_EQ(r.state.status, Status::chatter);
  const double zeno = std::sqrt(2 / 9.81) * 1.8 / 0.2;
  EXPECT_NEAR(r.state.t, zeno, 1e-6);
  EXPECT_GT(r.state.event_count[0], 60);
  EXPECT_LT(r.state.attempts, 100000);
}

TEST(Events, PerfectlyPlasticImpactEndsWithChatter) {
  // r = 0: the ball stays on the floor; the impact law cannot lift it off.
  Protocol p;
  p.t_end = 10.0;
  const auto r = run<CashKarp45, models::BouncingBall>({9.81, 0.0}, {1.0, 0.0}, p, tolerances<2>(1e-10, 1e-10));
  EXPECT_EQ(r.state.status, Status::chatter);
  EXPECT_NEAR(r.state.t, std::sqrt(2 / 9.81), 1e-8);
}

}  // namespace
}  // namespace odeatlas

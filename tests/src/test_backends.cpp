// The CPU backend: a batch gives what one-at-a-time integration gives, whatever the thread
// count, and a bad problem only marks itself.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "kernels/batch.hpp"
#include "kernels/methods/all_methods.hpp"
#include "models/registry.hpp"
#include "src/backends/backend.hpp"
#include "tests/kernels/test_support.hpp"

namespace odeatlas {
namespace {

BatchRequest harmonic_batch(long long n) {
  BatchRequest rq;
  rq.model = "harmonic";
  rq.solver.method = "dopri5";
  rq.solver.rtol = {1e-10};
  rq.solver.atol = {1e-10};
  rq.protocol.section_period = 1.0;
  rq.protocol.transient_periods = 1;
  rq.protocol.recorded_periods = 3;
  rq.protocol.t_end = 4.0;
  rq.count = n;
  rq.record_samples = true;
  rq.record_extrema = true;
  for (long long i = 0; i < n; ++i) rq.params.push_back(0.5 + 0.01 * double(i));
  rq.y0.assign(static_cast<std::size_t>(2 * n), 0.0);
  for (long long i = 0; i < n; ++i) rq.y0[static_cast<std::size_t>(i)] = 1.0;  // y1 = 1, y2 = 0
  return rq;
}

TEST(CpuBackend, BatchMatchesExactSolutionAndLayout) {
  const long long n = 300;
  const BatchRequest rq = harmonic_batch(n);
  BatchResult r;
  make_cpu_backend()->run(rq, r);
  ASSERT_EQ(r.status.size(), std::size_t(n));
  for (long long i = 0; i < n; ++i) {
    const double w = rq.params[static_cast<std::size_t>(i)];
    EXPECT_EQ(r.status[i], int(Status::completed));
    EXPECT_NEAR(r.y[i], std::cos(4 * w), 1e-8);
    EXPECT_NEAR(r.y[n + i], -w * std::sin(4 * w), 1e-8);
    for (int k = 0; k < 3; ++k) {  // samples at t = 2, 3, 4: [sample][component][problem]
      EXPECT_NEAR(r.samples[(k * 2 + 0) * n + i], std::cos((k + 2) * w), 1e-8);
      EXPECT_NEAR(r.samples[(k * 2 + 1) * n + i], -w * std::sin((k + 2) * w), 1e-8);
    }
    EXPECT_LE(r.maxima[i], 1.0 + 1e-9);
    EXPECT_GT(r.accepted[i], 0);
    EXPECT_GE(r.rhs_evaluations[i], 6 * r.accepted[i]);
  }
}

TEST(CpuBackend, ResultDoesNotDependOnThreadCount) {
  const BatchRequest rq = harmonic_batch(97);
  BatchResult a, b;
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  make_cpu_backend()->run(rq, a);
  omp_set_num_threads(std::max(2, threads));
  make_cpu_backend()->run(rq, b);
  omp_set_num_threads(threads);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.accepted, b.accepted);
}

TEST(CpuBackend, BadProblemsOnlyMarkThemselves) {
  BatchRequest rq;
  rq.model = "lorenz";
  rq.solver.rtol = {1e-9};
  rq.solver.atol = {1e-9};
  rq.solver.max_steps = 20000;
  rq.protocol.t_end = 5.0;
  rq.count = 4;
  // sigma, rho, beta rows; problem 1 has a NaN parameter, problem 2 an exploding rho.
  rq.params = {10, NAN, 10, 10, /**/ 28, 28, 1e200, 28, /**/ 8.0 / 3, 8.0 / 3, 8.0 / 3, 8.0 / 3};
  rq.y0 = {1, 1, 1, 1e300, /**/ 1, 1, 1, 1e300, /**/ 1, 1, 1, 1e300};
  BatchResult r;
  make_cpu_backend()->run(rq, r);
  EXPECT_EQ(r.status[0], int(Status::completed));
  EXPECT_NE(r.status[1], int(Status::completed));
  EXPECT_NE(r.status[2], int(Status::completed));
  EXPECT_NE(r.status[3], int(Status::completed));
  EXPECT_EQ(r.status[1], int(Status::non_finite));
}

TEST(CpuBackend, BatchEqualsDirectIntegrationAndCountsEvents) {
  BatchRequest rq;
  rq.model = "bouncing_ball";
  rq.solver.method = "rkck45";
  rq.solver.rtol = {1e-10};
  rq.solver.atol = {1e-10};
  rq.protocol.t_end = 3.0;
  rq.count = 5;
  rq.params = {9.81, 9.81, 9.81, 9.81, 9.81, /**/ 0.5, 0.6, 0.7, 0.8, 0.9};
  rq.y0 = {1, 1, 1, 1, 1, /**/ 0, 0, 0, 0, 0};
  BatchResult r;
  make_cpu_backend()->run(rq, r);
  for (int i = 0; i < 5; ++i) {
    const double params[2] = {9.81, rq.params[5 + i]};
    const auto direct = testing::run<CashKarp45, models::BouncingBall>(
        {params[0], params[1]}, {1.0, 0.0}, rq.protocol,
        testing::tolerances<2>(1e-10, 1e-10));
    EXPECT_EQ(r.y[i], direct.state.y[0]);
    EXPECT_EQ(r.y[5 + i], direct.state.y[1]);
    EXPECT_EQ(r.event_counts[i], direct.state.event_count[0]);
    EXPECT_GT(r.event_counts[i], 1);
  }
}

TEST(CpuBackend, TraceRowsAndCut) {
  TraceRequest rq;
  rq.model = "bouncing_ball";
  rq.params = {9.81, 0.8};
  rq.y0 = {1.0, 0.0};
  rq.protocol.t_end = HUGE_VAL;
  rq.protocol.stop_event = 0;
  rq.protocol.stop_count = 3;
  rq.solver.rtol = {1e-10};
  rq.solver.atol = {1e-10};
  const TraceResult r = make_cpu_backend()->trace(rq);
  ASSERT_EQ(r.kinds.size(), 4u);  // three impacts and the end
  EXPECT_EQ(r.kinds[0], 0);
  EXPECT_EQ(r.kinds[3], int(trace_end));
  EXPECT_EQ(r.status, int(Status::event_limit));
  rq.steps = true;
  rq.max_rows = 5;
  const TraceResult cut = make_cpu_backend()->trace(rq);
  EXPECT_EQ(cut.kinds.size(), 5u);
  EXPECT_GT(cut.rows_produced, 5);
}

TEST(Backends, UnknownBackendIsRejected) { EXPECT_THROW(make_backend("fpga"), std::invalid_argument); }

}  // namespace
}  // namespace odeatlas

namespace odeatlas {
namespace {

constexpr double pi = 3.14159265358979323846;

TEST(Diagnostics, PeriodOfTheAttractorOnTheSection) {
  // x = cos t sampled every T: period 1 for T = 2 pi, 2 for T = pi, 3 for T = 2 pi / 3, none
  // for T = 1 (incommensurate), none for the chaotic Duffing below.
  BatchRequest rq;
  rq.model = "harmonic";
  rq.solver.rtol = {1e-11};
  rq.solver.atol = {1e-11};
  rq.record_period = true;
  rq.section_points = 12;
  const std::vector<std::pair<double, int>> cases = {{2 * pi, 1}, {pi, 2}, {2 * pi / 3, 3}, {1.0, 0}, {2 * pi / 5, 5}};
  for (const auto& [T, expected] : cases) {
    rq.protocol.section_period = T;
    rq.protocol.transient_periods = 3;
    rq.protocol.recorded_periods = 20;
    rq.protocol.t_end = rq.protocol.section_time(23);
    rq.count = 1;
    rq.params = {1.0};
    rq.y0 = {1.0, 0.0};
    BatchResult r;
    make_cpu_backend()->run(rq, r);
    EXPECT_EQ(r.periods[0], expected) << "T = " << T;
    EXPECT_EQ(r.sample_counts[0], 20);
  }
  BatchRequest chaos = rq;  // the Lorenz attractor: no period
  chaos.model = "lorenz";
  chaos.params = {10.0, 28.0, 8.0 / 3.0};
  chaos.y0 = {1.0, 1.0, 1.0};
  chaos.protocol.section_period = 0.7;
  chaos.protocol.transient_periods = 50;
  chaos.protocol.recorded_periods = 32;
  chaos.protocol.t_end = chaos.protocol.section_time(82);
  chaos.section_points = 32;
  BatchResult r;
  make_cpu_backend()->run(chaos, r);
  EXPECT_EQ(r.periods[0], 0);
}

TEST(Diagnostics, LastSectionPointsAndCollapse) {
  BatchRequest rq;
  rq.model = "harmonic";
  rq.solver.rtol = {1e-11};
  rq.solver.atol = {1e-11};
  rq.record_samples = true;
  rq.record_collapse = true;
  rq.section_points = 3;
  rq.protocol.section_period = 0.5;
  rq.protocol.transient_periods = 2;
  rq.protocol.recorded_periods = 16;
  rq.protocol.t_end = rq.protocol.section_time(18);  // recorded part: t in (1, 9]
  rq.count = 1;
  rq.params = {1.0};
  rq.y0 = {2.0, 0.0};
  BatchResult r;
  make_cpu_backend()->run(rq, r);
  ASSERT_EQ(r.samples.size(), 3u * 2u);
  EXPECT_EQ(r.sample_counts[0], 16);
  // Recorded sample j is at t = 0.5 (3 + j); the ring keeps j = 13, 14, 15 (t = 8, 8.5, 9) in
  // slots 13 % 3 = 1, 2, 0.
  const double t_of_slot[3] = {9.0, 8.0, 8.5};
  for (int slot = 0; slot < 3; ++slot)
    EXPECT_NEAR(r.samples[static_cast<std::size_t>(slot * 2)], 2 * std::cos(t_of_slot[slot]), 1e-8);
  // y1 = 2 cos t on (1, 9]: its maximum 2 at t = 2 pi (to the spacing of accepted steps), then
  // the minimum after it 2 cos 9 at the end.
  EXPECT_NEAR(r.collapse[0], 2.0, 1e-3);
  EXPECT_LE(r.collapse[0], 2.0 + 1e-9);
  EXPECT_NEAR(r.collapse[1], 2 * std::cos(9.0), 1e-8);
}

}  // namespace
}  // namespace odeatlas

namespace odeatlas {
namespace {

double largest_lyapunov(const std::string& model, std::vector<double> params, std::vector<double> y0, double t_end,
                        double period, int transient) {
  BatchRequest rq;
  rq.model = model;
  rq.solver.method = "dopri5";
  rq.solver.rtol = {1e-10};
  rq.solver.atol = {1e-10};
  rq.record_lyapunov = true;
  rq.protocol.section_period = period;
  rq.protocol.transient_periods = transient;
  rq.protocol.recorded_periods = static_cast<int>(t_end / period) - transient;
  rq.protocol.t_end = rq.protocol.section_time(static_cast<long long>(t_end / period));
  rq.count = 1;
  rq.params = std::move(params);
  rq.y0 = std::move(y0);
  BatchResult r;
  make_cpu_backend()->run(rq, r);
  EXPECT_EQ(r.status[0], 0);
  EXPECT_EQ(r.dimension, 2 * static_cast<int>(rq.y0.size()) + 1);
  return r.lyapunov[0];
}

TEST(Lyapunov, LorenzMatchesThePublishedValue) {
  // Sprott: 0.9056 for sigma = 10, rho = 28, beta = 8/3 (RK4, 1e9 steps); over 2000 time units
  // the finite-time estimate is within about 1%.
  const double le = largest_lyapunov("lorenz", {10.0, 28.0, 8.0 / 3.0}, {1.0, 1.0, 1.0}, 2000.0, 1.0, 20);
  EXPECT_NEAR(le, 0.9056, 0.006);  // 0.9072 at T = 2000, 0.9064 at T = 5000 (dopri5 1e-10)
}

TEST(Lyapunov, DampedLinearOscillatorDecaysAtHalfTheDamping) {
  // x'' + k x' + x = a cos t (duffing with b = 0) is linear: both exponents are -k/2.
  const double le = largest_lyapunov("duffing", {0.2, 0.0, 0.3, 1.0}, {0.5, 0.0}, 400.0, 2 * 3.14159265358979323846, 2);
  EXPECT_NEAR(le, -0.1, 2e-3);
}

TEST(Lyapunov, HarmonicOscillatorIsNeutral) {
  const double le = largest_lyapunov("harmonic", {1.3}, {1.0, 0.0}, 500.0, 1.0, 10);
  EXPECT_NEAR(le, 0.0, 1e-2);
}

TEST(Lyapunov, ModelsWithEventsAreRefused) {
  BatchRequest rq;
  rq.model = "bouncing_ball";
  rq.record_lyapunov = true;
  rq.protocol.t_end = 1.0;
  rq.count = 1;
  rq.params = {9.81, 0.8};
  rq.y0 = {1.0, 0.0};
  BatchResult r;
  EXPECT_THROW(make_cpu_backend()->run(rq, r), std::invalid_argument);
}

}  // namespace
}  // namespace odeatlas

#include "src/scan/attractors.hpp"

namespace odeatlas {
namespace {

TEST(Multistability, CyclicShiftsOfOneOrbitAreOneAttractor) {
  // Harmonic oscillators sampled every half period are period 2. Members starting at (a, 0) and
  // (-a, 0) lie on the same orbit, half a period apart: one attractor. Another amplitude is
  // another orbit (neutral dynamics keep them apart).
  BatchRequest rq;
  rq.model = "harmonic";
  rq.solver.rtol = {1e-11};
  rq.solver.atol = {1e-11};
  rq.record_period = true;
  rq.section_points = 8;
  rq.protocol.section_period = 3.14159265358979323846;
  rq.protocol.transient_periods = 1;
  rq.protocol.recorded_periods = 8;
  rq.protocol.t_end = rq.protocol.section_time(9);
  rq.count = 4;  // one grid point, four members
  rq.params = {1.0, 1.0, 1.0, 1.0};
  rq.y0 = {1.0, -1.0, 0.5, 1.0, /**/ 0.0, 0.0, 0.0, 0.0};
  BatchResult r;
  make_cpu_backend()->run(rq, r);
  ASSERT_EQ(r.periods, (std::vector<int>{2, 2, 2, 2}));
  const Attractors a = group_attractors(r, 4, 2, 8, 1e-6);
  EXPECT_EQ(a.count, (std::vector<int>{2}));
  EXPECT_EQ(a.index, (std::vector<int>{0, 0, 1, 0}));
  EXPECT_DOUBLE_EQ(a.share[0], 0.75);
  EXPECT_DOUBLE_EQ(a.share[1], 0.25);
  EXPECT_TRUE(std::isnan(a.share[2]));
}

}  // namespace
}  // namespace odeatlas

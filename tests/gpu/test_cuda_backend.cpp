// The CUDA backend against the CPU backend on the same cases; every test skips cleanly when
// the build has no CUDA or the machine has no usable GPU.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "kernels/observers.hpp"
#include "kernels/status.hpp"
#include "src/backends/backend.hpp"

namespace odeatlas {
namespace {

#define SKIP_WITHOUT_GPU()                        \
  do {                                            \
    std::string why;                              \
    if (!cuda_usable(&why)) GTEST_SKIP() << why;  \
  } while (0)

void run_both(const BatchRequest& rq, BatchResult& cpu, BatchResult& gpu) {
  make_cpu_backend()->run(rq, cpu);
  make_cuda_backend()->run(rq, gpu);
}

/// Relative agreement to `tol`, for all but `allowed_fraction` of the entries.
void expect_close(const std::vector<double>& a, const std::vector<double>& b, double tol, const char* what,
                  double allowed_fraction = 0.0) {
  ASSERT_EQ(a.size(), b.size()) << what;
  std::size_t bad = 0;
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double d = std::fabs(a[i] - b[i]) / std::max(1.0, std::fabs(a[i]));
    if (!(d <= tol) && !(std::isnan(a[i]) && std::isnan(b[i]))) ++bad;
    if (d > worst) worst = d;
  }
  EXPECT_LE(bad, static_cast<std::size_t>(allowed_fraction * static_cast<double>(a.size())))
      << what << ": " << bad << " of " << a.size() << " differ, worst relative difference " << worst;
}

BatchRequest grid(const std::string& model, const std::string& method, long long n, double tol) {
  BatchRequest rq;
  rq.model = model;
  rq.solver.method = method;
  rq.solver.rtol = {tol};
  rq.solver.atol = {tol};
  rq.count = n;
  return rq;
}

TEST(CudaBackend, HarmonicSectionsMatchCpu) {
  SKIP_WITHOUT_GPU();
  const long long n = 5000;
  BatchRequest rq = grid("harmonic", "dopri5", n, 1e-10);
  rq.protocol.section_period = 0.7;
  rq.protocol.transient_periods = 3;
  rq.protocol.recorded_periods = 8;
  rq.protocol.t_end = rq.protocol.section_time(11);
  rq.outputs.add(Output::sections).add(Output::maxima).add(Output::minima).add(Output::winding).add(Output::min_speed);
  for (long long i = 0; i < n; ++i) rq.params.push_back(0.2 + 3.0 * double(i) / n);
  rq.y0.assign(2 * n, 1.0);
  BatchResult c, g;
  run_both(rq, c, g);
  EXPECT_EQ(c.get<Output::status>(), g.get<Output::status>());
  expect_close(c.get<Output::final_state>(), g.get<Output::final_state>(), 1e-8, "final state");
  expect_close(c.get<Output::sections>(), g.get<Output::sections>(), 1e-8, "section samples");
  // Extrema are taken over accepted step points; FMA contraction on the GPU shifts the step
  // sequence slightly, so they agree to the step spacing's effect, not to the tolerance.
  expect_close(c.get<Output::maxima>(), g.get<Output::maxima>(), 1e-6, "maxima");
  expect_close(c.get<Output::min_speed>(), g.get<Output::min_speed>(), 1e-6, "min_speed");
  expect_close(c.get<Output::winding>(), g.get<Output::winding>(), 0.0, "winding");
  for (long long i = 0; i < n; ++i) {  // y1 = cos(w t) + sin(w t) / w from (1, 1)
    const double w = rq.params[i], t = rq.protocol.t_end;
    EXPECT_NEAR(g.get<Output::final_state>()[i], std::cos(w * t) + std::sin(w * t) / w, 1e-7 * std::max(1.0, 1.0 / w));
  }
}

TEST(CudaBackend, LorenzShortTimeMatchesCpu) {
  SKIP_WITHOUT_GPU();
  const long long n = 4096;
  BatchRequest rq = grid("lorenz", "rkck45", n, 1e-11);
  rq.protocol.t_end = 1.0;
  for (long long i = 0; i < n; ++i) rq.params.push_back(10.0);
  for (long long i = 0; i < n; ++i) rq.params.push_back(20.0 + 10.0 * double(i) / n);
  for (long long i = 0; i < n; ++i) rq.params.push_back(8.0 / 3.0);
  rq.y0.assign(3 * n, 1.0);
  BatchResult c, g;
  run_both(rq, c, g);
  EXPECT_EQ(c.get<Output::status>(), g.get<Output::status>());
  expect_close(c.get<Output::final_state>(), g.get<Output::final_state>(), 1e-7, "final state");
}

TEST(CudaBackend, DuffingRk4FixedStepMatchesCpu) {
  SKIP_WITHOUT_GPU();
  const long long n = 2048;
  BatchRequest rq = grid("duffing", "rk4", n, 1e-8);
  rq.solver.fixed_step = 0.01;
  rq.protocol.section_period = 2 * M_PI;
  rq.protocol.transient_periods = 5;
  rq.protocol.recorded_periods = 5;
  rq.protocol.t_end = rq.protocol.section_time(10);
  rq.outputs.add(Output::sections);
  for (double v : {0.2, 1.0, 0.3}) for (long long i = 0; i < n; ++i) rq.params.push_back(v);
  for (long long i = 0; i < n; ++i) rq.params.push_back(0.5 + double(i) / n);
  rq.y0.assign(2 * n, 0.1);
  BatchResult c, g;
  run_both(rq, c, g);
  EXPECT_EQ(c.get<Output::status>(), g.get<Output::status>());
  EXPECT_EQ(c.get<Output::accepted>(), g.get<Output::accepted>());
  expect_close(c.get<Output::sections>(), g.get<Output::sections>(), 1e-9, "section samples");
}

TEST(CudaBackend, BouncingBallEventsMatchCpu) {
  SKIP_WITHOUT_GPU();
  const long long n = 1000;
  BatchRequest rq = grid("bouncing_ball", "rkck45", n, 1e-10);
  rq.protocol.t_end = 3.0;
  for (long long i = 0; i < n; ++i) rq.params.push_back(9.81);
  for (long long i = 0; i < n; ++i) rq.params.push_back(0.3 + 0.65 * double(i) / n);
  for (long long i = 0; i < n; ++i) rq.y0.push_back(0.5 + double(i) / n);
  for (long long i = 0; i < n; ++i) rq.y0.push_back(0.0);
  BatchResult c, g;
  run_both(rq, c, g);
  EXPECT_EQ(c.get<Output::status>(), g.get<Output::status>());
  EXPECT_EQ(c.get<Output::event_counts>(), g.get<Output::event_counts>());
  expect_close(c.get<Output::final_state>(), g.get<Output::final_state>(), 1e-7, "final state");
}

TEST(CudaBackend, PressureReliefValveGrazingProtocolMatchesCpu) {
  SKIP_WITHOUT_GPU();
  // 64 x 64 initial conditions around the second focal point, stopped at the 3rd impact.
  const long long side = 64, n = side * side;
  BatchRequest rq = grid("pressure_relief_valve", "rkck45", n, 1e-10);
  rq.protocol.t_end = 200;
  rq.protocol.stop_event = 0;
  rq.protocol.stop_count = 3;
  rq.outputs.add(Output::event_time).add(Output::event_state).add(Output::min_speed);
  for (double v : {1.25, 10.0, 20.0, 0.3, 0.8}) rq.params.insert(rq.params.end(), n, v);
  rq.y0.assign(n, 0.0);
  for (long long i = 0; i < n; ++i) rq.y0.push_back(0.76 + 0.05 * double(i % side) / side);
  for (long long i = 0; i < n; ++i) rq.y0.push_back(7.3 + 0.06 * double(i / side) / side);
  BatchResult c, g;
  run_both(rq, c, g);
  EXPECT_EQ(c.get<Output::status>(), g.get<Output::status>());
  EXPECT_EQ(c.get<Output::event_counts>(), g.get<Output::event_counts>());
  // A cell right at a grazing line may graze on one backend and just miss on the other (FMA
  // contraction moves the trajectory by ~1e-10): allow those few.
  expect_close(c.get<Output::event_time>(), g.get<Output::event_time>(), 1e-6, "event time", 0.01);
  expect_close(c.get<Output::event_state>(), g.get<Output::event_state>(), 1e-5, "event state (y2E)", 0.01);
  expect_close(c.get<Output::min_speed>(), g.get<Output::min_speed>(), 1e-5, "min_speed", 0.01);
}

TEST(CudaBackend, FailureStatusesMatchCpu) {
  SKIP_WITHOUT_GPU();
  BatchRequest rq = grid("lorenz", "dopri5", 4, 1e-9);
  rq.solver.max_steps = 20000;
  rq.protocol.t_end = 5.0;
  rq.params = {10, NAN, 10, 10, 28, 28, 1e200, 28, 8.0 / 3, 8.0 / 3, 8.0 / 3, 8.0 / 3};
  rq.y0 = {1, 1, 1, 1e300, 1, 1, 1, 1e300, 1, 1, 1, 1e300};
  BatchResult c, g;
  run_both(rq, c, g);
  EXPECT_EQ(c.get<Output::status>(), g.get<Output::status>());
  EXPECT_EQ(g.get<Output::status>()[0], int(Status::completed));
  EXPECT_EQ(g.get<Output::status>()[1], int(Status::non_finite));
}

/// n damped driven Duffing oscillators x'' + 0.2 x' + x + x^3 = a cos t from rest, a over
/// [0.1, 20.1) in `levels` steps, sampled every forcing period, early stop on (window 24).
BatchRequest duffing_early_stop(long long n, int levels, double tol, int transient, double early_tolerance) {
  BatchRequest rq = grid("duffing", "rkck45", n, tol);
  const double pi = 3.14159265358979323846;
  rq.protocol.section_period = 2 * pi;
  rq.protocol.transient_periods = transient;
  rq.protocol.recorded_periods = 16;
  rq.protocol.t_end = rq.protocol.section_time(transient + 16);
  rq.protocol.early_stop.window = 24;
  rq.protocol.early_stop.max_period = 6;
  rq.protocol.early_stop.tolerance = early_tolerance;
  rq.protocol.early_stop.recorded = 16;
  rq.outputs.add(Output::period).add(Output::transient_length);
  rq.section_points = 8;
  rq.period_tolerance = 1e-5;
  for (const double v : {0.2, 1.0}) rq.params.insert(rq.params.end(), n, v);  // k, b
  for (long long i = 0; i < n; ++i) rq.params.push_back(0.1 + 20.0 * double(i % levels) / levels);  // a
  rq.params.insert(rq.params.end(), n, 1.0);  // omega
  rq.y0.assign(2 * n, 0.0);
  return rq;
}

TEST(CudaBackend, EarlyStopMatchesCpu) {
  // Damped driven Duffing oscillators settling on periodic orbits (and some not, at large
  // forcing): the same transient ends, periods and last section points on both backends; in a
  // batch larger than the GPU holds at once, so the problem queue refills lanes whose
  // transients ended early.
  SKIP_WITHOUT_GPU();
  const long long n = 120000;
  BatchRequest rq = duffing_early_stop(n, 4000, 1e-9, 120, 1e-7);
  rq.outputs.add(Output::sections);
  BatchResult cpu, gpu;
  run_both(rq, cpu, gpu);
  long long ended = 0, same = 0;
  for (long long i = 0; i < n; ++i) {
    ended += cpu.get<Output::transient_length>()[i] < 120;
    same += cpu.get<Output::transient_length>()[i] == gpu.get<Output::transient_length>()[i] && cpu.get<Output::period>()[i] == gpu.get<Output::period>()[i];
  }
  EXPECT_GT(ended, n / 4);
  EXPECT_LT(ended, n);
  EXPECT_GE(same, n - n / 100);  // a few orbits at the tolerance's edge may end one period apart
  EXPECT_EQ(cpu.get<Output::status>(), gpu.get<Output::status>());
  expect_close(cpu.get<Output::sections>(), gpu.get<Output::sections>(), 1e-5, "early-stop section points", 0.02);
}

TEST(CudaBackend, VariationalEarlyStopMatchesCpu) {
  // The same with the Lyapunov exponent: the Floquet test (kernels/floquet.hpp) ends the
  // transients of orbits with complex multipliers on both backends, with the same exponents.
  SKIP_WITHOUT_GPU();
  const long long n = 10000;
  BatchRequest rq = duffing_early_stop(n, 1000, 1e-10, 200, 1e-8);
  rq.outputs.add(Output::lyapunov);
  BatchResult cpu, gpu;
  run_both(rq, cpu, gpu);
  long long ended = 0, same = 0, close = 0;
  for (long long i = 0; i < n; ++i) {
    const bool both = cpu.get<Output::transient_length>()[i] < 200 && gpu.get<Output::transient_length>()[i] < 200;
    ended += cpu.get<Output::transient_length>()[i] < 200;
    same += cpu.get<Output::transient_length>()[i] == gpu.get<Output::transient_length>()[i];
    close += both && std::fabs(cpu.get<Output::lyapunov>()[i] - gpu.get<Output::lyapunov>()[i]) < 1e-6;
  }
  EXPECT_GT(ended, n / 2);  // nearly all (19,730 of 20,000 on the CPU at twice the density)
  EXPECT_GE(same, n - n / 100);
  EXPECT_GE(close, ended - n / 100);
  EXPECT_EQ(cpu.get<Output::status>(), gpu.get<Output::status>());
}

TEST(CudaBackend, TraceMatchesCpu) {
  SKIP_WITHOUT_GPU();
  TraceRequest rq;
  rq.model = "bouncing_ball";
  rq.params = {9.81, 0.8};
  rq.y0 = {1.0, 0.0};
  rq.protocol.t_end = 10.0;  // runs into chatter
  rq.solver.method = "dopri5";
  rq.solver.rtol = {1e-11};
  rq.solver.atol = {1e-11};
  const TraceResult c = make_cpu_backend()->trace(rq);
  const TraceResult g = make_cuda_backend()->trace(rq);
  EXPECT_EQ(g.status, int(Status::chatter));
  EXPECT_EQ(c.status, g.status);
  ASSERT_EQ(c.kinds.size(), g.kinds.size());
  EXPECT_EQ(c.kinds, g.kinds);
  expect_close(c.rows, g.rows, 1e-8, "trace rows");
}

}  // namespace
}  // namespace odeatlas

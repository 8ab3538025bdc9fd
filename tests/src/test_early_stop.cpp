// The early end of a section protocol's transient (kernels/early_stop.hpp), checked against the
// fixed protocol on orbits with known behaviour: a damped driven Duffing oscillator that settles
// on a period-1 orbit, a harmonic oscillator sampled at a third of its period (period 3 from the
// start), and the Lorenz attractor (chaos: never converges, so the full protocol runs).
#include <gtest/gtest.h>

#include <cmath>

#include "kernels/early_stop.hpp"
#include "src/backends/backend.hpp"
#include "src/job/job_parser.hpp"
#include "src/util/errors.hpp"

namespace odeatlas {
namespace {

constexpr double pi = 3.14159265358979323846;

BatchRequest sectioned(const std::string& model, std::vector<double> params, std::vector<double> y0, double period,
                       int transient, int recorded) {
  BatchRequest rq;
  rq.model = model;
  rq.solver.method = "rkck45";
  rq.solver.rtol = {1e-10};
  rq.solver.atol = {1e-10};
  rq.protocol.section_period = period;
  rq.protocol.transient_periods = transient;
  rq.protocol.recorded_periods = recorded;
  rq.protocol.t_end = rq.protocol.section_time(transient + recorded);
  rq.count = 1;
  rq.params = std::move(params);
  rq.y0 = std::move(y0);
  rq.outputs.add(Output::sections).add(Output::period).add(Output::maxima).add(Output::minima).add(Output::winding).add(Output::transient_length);
  rq.section_points = 8;
  rq.max_period = 6;
  rq.period_tolerance = 1e-6;
  return rq;
}

BatchRequest with_early_stop(BatchRequest rq, int window = 24) {
  rq.protocol.early_stop.window = window;
  rq.protocol.early_stop.max_period = window / 2 < rq.max_period ? window / 2 : rq.max_period;
  rq.protocol.early_stop.tolerance = 1e-9;
  rq.protocol.early_stop.recorded = 16;
  return rq;
}

BatchResult run_cpu(const BatchRequest& rq) {
  BatchResult r;
  make_cpu_backend()->run(rq, r);
  return r;
}

/// The kept section points of problem 0, oldest first: [point][component].
std::vector<std::vector<double>> kept_points(const BatchResult& r, int capacity) {
  const int count = r.get<Output::section_counts>()[0], kept = count < capacity ? count : capacity;
  std::vector<std::vector<double>> out;
  for (int k = 0; k < kept; ++k) {
    const int slot = (count - kept + k) % capacity;
    out.push_back({r.get<Output::sections>()[static_cast<std::size_t>(slot * r.dimension)], r.get<Output::sections>()[static_cast<std::size_t>(slot * r.dimension + 1)]});
  }
  return out;
}

TEST(EarlyStop, RecordingLengthEndsAtTheFixedProtocolsPhase) {
  Protocol p;
  p.transient_periods = 100;
  p.recorded_periods = 64;
  // ended at 40 with period 3, at least 16 recorded: 16 + (164 - 40 - 16) mod 3 = 16 + 0
  EXPECT_EQ(shortened_recording(p, 40, 3, 16), 16);
  EXPECT_EQ(shortened_recording(p, 41, 3, 16), 18);  // 41 + 18 = 59 = 164 - 105, 105 = 35 * 3
  EXPECT_EQ(shortened_recording(p, 41, 1, 16), 16);
  for (int ended = 10; ended < 100; ++ended)
    for (int period = 1; period <= 6; ++period) {
      const int r = shortened_recording(p, ended, period, 16);
      EXPECT_GE(r, 16);
      EXPECT_LT(r, 16 + period);
      EXPECT_EQ((164 - ended - r) % period, 0);
    }
}

TEST(EarlyStop, SettledOrbitEndsTheTransientAndMatchesTheFixedProtocol) {
  // x'' + 0.2 x' + x + x^3 = 0.3 cos t: a period-1 orbit, approached by a factor e^(-0.2 pi) per period.
  const BatchRequest fixed = sectioned("duffing", {0.2, 1.0, 0.3, 1.0}, {1.0, 0.0}, 2 * pi, 400, 64);
  const BatchResult a = run_cpu(fixed);
  const BatchResult b = run_cpu(with_early_stop(fixed));
  ASSERT_EQ(a.get<Output::status>()[0], static_cast<int>(Status::completed));
  ASSERT_EQ(b.get<Output::status>()[0], static_cast<int>(Status::completed));
  EXPECT_EQ(a.get<Output::transient_length>()[0], 400);
  EXPECT_GT(b.get<Output::transient_length>()[0], 24);
  EXPECT_LT(b.get<Output::transient_length>()[0], 120);  // converged to 1e-9 within a hundred periods
  EXPECT_EQ(b.get<Output::period>()[0], 1);
  EXPECT_EQ(a.get<Output::period>()[0], 1);
  EXPECT_EQ(b.get<Output::section_counts>()[0], 16);  // recorded: max(16, kept 8, 2 p)
  EXPECT_LT(b.get<Output::accepted>()[0] * 3, a.get<Output::accepted>()[0]);
  const auto pa = kept_points(a, 8), pb = kept_points(b, 8);
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t k = 0; k < pa.size(); ++k)
    for (int c = 0; c < 2; ++c) EXPECT_NEAR(pa[k][c], pb[k][c], 1e-8) << "point " << k;
  for (int c = 0; c < 2; ++c) {
    EXPECT_NEAR(a.get<Output::maxima>()[c], b.get<Output::maxima>()[c], 1e-8);
    EXPECT_NEAR(a.get<Output::minima>()[c], b.get<Output::minima>()[c], 1e-8);
  }
  EXPECT_NEAR(a.get<Output::winding>()[0], 1.0, 1.0 / 64);
  EXPECT_NEAR(b.get<Output::winding>()[0], 1.0, 1.0 / 16);
}

TEST(EarlyStop, PeriodThreeKeepsTheFixedProtocolsOrderOfPoints) {
  // cos t sampled every 2 pi / 3: period 3 from the first sample on; the kept points must come
  // in the order of the fixed protocol's last ones (the recording ends at the same phase).
  const BatchRequest fixed = sectioned("harmonic", {1.0}, {1.0, 0.0}, 2 * pi / 3, 200, 31);
  const BatchResult a = run_cpu(fixed);
  const BatchResult b = run_cpu(with_early_stop(fixed));
  EXPECT_EQ(b.get<Output::transient_length>()[0], 24);  // the first full window
  EXPECT_EQ(a.get<Output::period>()[0], 3);
  EXPECT_EQ(b.get<Output::period>()[0], 3);
  EXPECT_EQ((24 + b.get<Output::section_counts>()[0]) % 3, (200 + 31) % 3);
  const auto pa = kept_points(a, 8), pb = kept_points(b, 8);
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t k = 0; k < pa.size(); ++k)
    for (int c = 0; c < 2; ++c) EXPECT_NEAR(pa[k][c], pb[k][c], 1e-7) << "point " << k;
}

TEST(EarlyStop, ChaosRunsTheFullProtocolUnchanged) {
  const BatchRequest fixed = sectioned("lorenz", {10.0, 28.0, 8.0 / 3.0}, {1.0, 1.0, 1.0}, 0.7, 120, 16);
  const BatchResult a = run_cpu(fixed);
  const BatchResult b = run_cpu(with_early_stop(fixed));
  EXPECT_EQ(b.get<Output::transient_length>()[0], 120);
  EXPECT_EQ(b.get<Output::period>()[0], 0);
  EXPECT_EQ(a.get<Output::accepted>()[0], b.get<Output::accepted>()[0]);
  EXPECT_EQ(a.get<Output::final_state>(), b.get<Output::final_state>());  // the same steps: bit for bit
  EXPECT_EQ(a.get<Output::sections>(), b.get<Output::sections>());
}

TEST(EarlyStop, ShortWindowOnlyEndsOnShortPeriods) {
  // a window of 4 points sees periods 1 and 2 only: period 3 never ends the transient
  const BatchRequest fixed = sectioned("harmonic", {1.0}, {1.0, 0.0}, 2 * pi / 3, 60, 8);
  const BatchResult b = run_cpu(with_early_stop(fixed, 4));
  EXPECT_EQ(b.get<Output::transient_length>()[0], 60);
  const BatchResult c = run_cpu(with_early_stop(sectioned("harmonic", {1.0}, {1.0, 0.0}, pi, 60, 8), 4));
  EXPECT_EQ(c.get<Output::transient_length>()[0], 4);
}

/// The variational run of a linear Duffing oscillator x'' + k x' + x = cos t: its exponent is
/// known in closed form, and its transient converges at the same rate.
BatchRequest linear_oscillator(double k, int transient) {
  BatchRequest rq = sectioned("duffing", {k, 0.0, 1.0, 1.0}, {0.5, 0.0}, 2 * pi, transient, 64);
  rq.outputs.add(Output::lyapunov);
  return rq;
}

TEST(EarlyStop, ComplexFloquetPairEndsEarlyWithTheExactExponent) {
  // k = 0.2: multipliers e^((-0.1 +- i sqrt(0.99)) 2 pi), a complex pair; the tangent vector
  // rotates for ever, so only the monodromy recurrence settles (kernels/floquet.hpp).
  const BatchRequest fixed = linear_oscillator(0.2, 400);
  const BatchResult a = run_cpu(fixed);
  const BatchResult b = run_cpu(with_early_stop(fixed));
  ASSERT_EQ(b.get<Output::status>()[0], static_cast<int>(Status::completed));
  EXPECT_EQ(a.get<Output::transient_length>()[0], 400);
  EXPECT_LT(b.get<Output::transient_length>()[0], 120);
  EXPECT_EQ(b.get<Output::period>()[0], 1);
  EXPECT_NEAR(b.get<Output::lyapunov>()[0], -0.1, 1e-7);  // exact for the orbit
  EXPECT_NEAR(a.get<Output::lyapunov>()[0], -0.1, 2e-3);  // the fixed protocol's slope over 64 periods oscillates
  EXPECT_LT(b.get<Output::accepted>()[0] * 3, a.get<Output::accepted>()[0]);
}

TEST(EarlyStop, RealFloquetMultipliersEndEarlyOnTheSettledGrowth) {
  // k = 3, overdamped: exponents (-3 +- sqrt 5) / 2; the tangent vector aligns with the slower
  // direction within a period, so the recurrence is undetermined and the growth test decides.
  const double exact = (-3.0 + std::sqrt(5.0)) / 2;
  const BatchRequest fixed = linear_oscillator(3.0, 200);
  const BatchResult b = run_cpu(with_early_stop(fixed));
  EXPECT_LT(b.get<Output::transient_length>()[0], 60);
  EXPECT_NEAR(b.get<Output::lyapunov>()[0], exact, 1e-6);
  EXPECT_NEAR(run_cpu(fixed).get<Output::lyapunov>()[0], exact, 1e-6);
}

Job early_stop_job(const std::string& protocol_extra, const std::string& output_extra = "") {
  const std::string text = "model = \"harmonic\"\n[initial_state]\ny1 = 1.0\n[protocol]\nsection_period = 1.0\n"
                           "transient_periods = 10\nrecorded_periods = 4\n" + protocol_extra +
                           "[output]\nfields = [\"period\"]\n" + output_extra;
  return parse_job(text, "early.toml", {});
}

TEST(EarlyStop, JobKeysAndTheirErrors) {
  const Job j = early_stop_job("early_stop = true\nearly_stop_tolerance = 1e-7\n", "max_period = 5\n");
  EXPECT_EQ(j.protocol.early_stop.window, 20);  // 4 max_period
  EXPECT_EQ(j.protocol.early_stop.max_period, 5);
  EXPECT_DOUBLE_EQ(j.protocol.early_stop.tolerance, 1e-7);
  EXPECT_EQ(early_stop_job("early_stop = false\n").protocol.early_stop.window, 0);
  EXPECT_EQ(early_stop_job("").protocol.early_stop.window, 0);
  const Job w = early_stop_job("early_stop = true\nearly_stop_window = 6\nearly_stop_recorded = 3\n");
  EXPECT_EQ(w.protocol.early_stop.max_period, 3);
  EXPECT_EQ(w.protocol.early_stop.recorded, 3);
  auto message = [](const std::string& extra) {
    try {
      early_stop_job(extra);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("early_stop_window = 8\n").find("early.toml:8: protocol.early_stop_window: needs protocol.early_stop = true"), std::string::npos)
      << message("early_stop_window = 8\n");
  EXPECT_NE(message("early_stop = 1\n").find("protocol.early_stop: expected true or false"), std::string::npos);
  EXPECT_NE(message("early_stop = true\nearly_stop_window = 1\n").find("protocol.early_stop_window: 1 is out of range"), std::string::npos);
  EXPECT_NE(message("early_stop = true\nearly_stop_tolerance = 0\n").find("must be > 0"), std::string::npos);
}

}  // namespace
}  // namespace odeatlas

// Diagnostics computed while integrating, checked on orbits with known answers: the period on
// the section, the last section points and the collapse pair, the largest Lyapunov exponent,
// and multistability among ensemble members.
#include <gtest/gtest.h>

#include <cmath>

#include "src/backends/backend.hpp"
#include "src/scan/attractors.hpp"

namespace odeatlas {
namespace {

constexpr double pi = 3.14159265358979323846;

/// Harmonic oscillators (omega = 1) from (x0, 0), sampled every `period`: `transient` samples,
/// then `recorded` ones, with dopri5 at 1e-11.
BatchRequest sectioned_harmonic(const std::vector<double>& x0, double period, int transient, int recorded) {
  BatchRequest rq;
  rq.model = "harmonic";
  rq.solver.method = "dopri5";
  rq.solver.rtol = {1e-11};
  rq.solver.atol = {1e-11};
  rq.protocol.section_period = period;
  rq.protocol.transient_periods = transient;
  rq.protocol.recorded_periods = recorded;
  rq.protocol.t_end = rq.protocol.section_time(transient + recorded);
  rq.count = static_cast<long long>(x0.size());
  rq.params.assign(x0.size(), 1.0);
  rq.y0 = x0;
  rq.y0.resize(2 * x0.size(), 0.0);
  return rq;
}

BatchResult run_cpu(const BatchRequest& rq) {
  BatchResult r;
  make_cpu_backend()->run(rq, r);
  return r;
}

TEST(Diagnostics, TimeOfMaximumIsWhenTheRecordedMaximumIsReached) {
  // y1 = cos(t + phi), y2 = -sin(t + phi), recorded over [1.5, 7.5] (shorter than 2 pi): each
  // component's one maximum inside is at t + phi = 2 pi k (y1) and 3 pi/2 + 2 pi k (y2).
  const std::vector<double> phases{0.3, 1.7, 4.0};
  BatchRequest rq = sectioned_harmonic(std::vector<double>(phases.size(), 0.0), 1.5, 1, 4);
  const std::size_t n = phases.size();
  for (std::size_t i = 0; i < n; ++i) {
    rq.y0[i] = std::cos(phases[i]);
    rq.y0[n + i] = -std::sin(phases[i]);
  }
  rq.outputs.add(Output::time_of_max).add(Output::maxima);
  const BatchResult r = run_cpu(rq);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t c = 0; c < 2; ++c) {
      const double peak_phase = c == 0 ? 2 * pi : 1.5 * pi;
      double peak = std::fmod(peak_phase - phases[i], 2 * pi);
      while (peak < 1.5) peak += 2 * pi;
      const double t = r.get<Output::time_of_max>()[c * n + i], max = r.get<Output::maxima>()[c * n + i];
      const double exact = c == 0 ? std::cos(t + phases[i]) : -std::sin(t + phases[i]);
      EXPECT_NEAR(t, peak, 0.2) << "phase " << phases[i] << ", component " << c;  // within a step of it
      EXPECT_NEAR(max, exact, 1e-9) << "the maximum is the state at that time";
      EXPECT_GT(max, 0.98);
    }
}

TEST(Diagnostics, PeriodOfTheAttractorOnTheSection) {
  // x = cos t sampled every T: period 1 for T = 2 pi, 2 for pi, 3 for 2 pi/3, 5 for 2 pi/5,
  // none for T = 1 (incommensurate).
  for (const auto& [T, expected] : std::vector<std::pair<double, int>>{{2 * pi, 1}, {pi, 2}, {2 * pi / 3, 3}, {1.0, 0}, {2 * pi / 5, 5}}) {
    BatchRequest rq = sectioned_harmonic({1.0}, T, 3, 20);
    rq.outputs.add(Output::period);
    rq.section_points = 12;
    const BatchResult r = run_cpu(rq);
    EXPECT_EQ(r.get<Output::period>()[0], expected) << "T = " << T;
    EXPECT_EQ(r.get<Output::section_counts>()[0], 20);
  }
  BatchRequest chaos = sectioned_harmonic({1.0}, 0.7, 50, 32);  // then made the Lorenz attractor: no period
  chaos.model = "lorenz";
  chaos.params = {10.0, 28.0, 8.0 / 3.0};
  chaos.y0 = {1.0, 1.0, 1.0};
  chaos.outputs.add(Output::period);
  chaos.section_points = 32;
  EXPECT_EQ(run_cpu(chaos).get<Output::period>()[0], 0);
}

TEST(Diagnostics, PeriodIgnoresTheVariationalComponents) {
  BatchRequest rq = sectioned_harmonic({1.0}, pi, 2, 8);
  rq.outputs.add(Output::period);
  rq.outputs.add(Output::lyapunov);
  rq.section_points = 8;
  EXPECT_EQ(run_cpu(rq).get<Output::period>()[0], 2);  // x alternates; w and L (not periodic) are not compared
}

TEST(Diagnostics, LastSectionPointsAndCollapse) {
  BatchRequest rq = sectioned_harmonic({2.0}, 0.5, 2, 16);  // recorded part: t in (1, 9]
  rq.outputs.add(Output::sections);
  rq.outputs.add(Output::collapse);
  rq.section_points = 3;
  const BatchResult r = run_cpu(rq);
  ASSERT_EQ(r.get<Output::sections>().size(), 3u * 2u);
  EXPECT_EQ(r.get<Output::section_counts>()[0], 16);
  // Recorded sample j is at t = 0.5 (3 + j); the ring keeps j = 13, 14, 15 (t = 8, 8.5, 9) in
  // slots 13 % 3 = 1, 2, 0.
  const double t_of_slot[3] = {9.0, 8.0, 8.5};
  for (int slot = 0; slot < 3; ++slot)
    EXPECT_NEAR(r.get<Output::sections>()[static_cast<std::size_t>(slot * 2)], 2 * std::cos(t_of_slot[slot]), 1e-8);
  // y1 = 2 cos t on (1, 9]: its maximum 2 at t = 2 pi (to the spacing of accepted steps), then
  // the minimum after it, 2 cos 9 at the end.
  EXPECT_NEAR(r.get<Output::collapse>()[0], 2.0, 1e-3);
  EXPECT_LE(r.get<Output::collapse>()[0], 2.0 + 1e-9);
  EXPECT_NEAR(r.get<Output::collapse>()[1], 2 * std::cos(9.0), 1e-8);
}

double largest_lyapunov(const std::string& model, std::vector<double> params, std::vector<double> y0, double t_end,
                        double period, int transient) {
  BatchRequest rq = sectioned_harmonic({0.0}, period, transient, static_cast<int>(t_end / period) - transient);
  rq.model = model;
  rq.solver.rtol = {1e-10};
  rq.solver.atol = {1e-10};
  rq.outputs.add(Output::lyapunov);
  rq.params = std::move(params);
  rq.y0 = std::move(y0);
  const BatchResult r = run_cpu(rq);
  EXPECT_EQ(r.get<Output::status>()[0], 0);
  EXPECT_EQ(r.dimension, 2 * static_cast<int>(rq.y0.size()) + 1);
  return r.get<Output::lyapunov>()[0];
}

TEST(Lyapunov, LorenzMatchesThePublishedValue) {
  // Sprott: 0.9056 for sigma = 10, rho = 28, beta = 8/3 (RK4, 1e9 steps).
  const double le = largest_lyapunov("lorenz", {10.0, 28.0, 8.0 / 3.0}, {1.0, 1.0, 1.0}, 2000.0, 1.0, 20);
  EXPECT_NEAR(le, 0.9056, 0.006);  // 0.9076 at T = 2000, 0.9051 at T = 5000 (dopri5 1e-10)
}

TEST(Lyapunov, DampedLinearOscillatorDecaysAtHalfTheDamping) {
  // x'' + k x' + x = a cos t (duffing with b = 0) is linear: both exponents are -k/2.
  EXPECT_NEAR(largest_lyapunov("duffing", {0.2, 0.0, 0.3, 1.0}, {0.5, 0.0}, 400.0, 2 * pi, 2), -0.1, 2e-3);
}

TEST(Lyapunov, DecayingStateStillGivesTheExponent) {
  // Unforced (a = 0): the state decays like exp(-t/10) to far below the tolerances, so the
  // state's error lets the steps grow to the method's stability limit; the tangent vector, of
  // unit size, must still be integrated to the tolerance (its own error test, substeps).
  EXPECT_NEAR(largest_lyapunov("duffing", {0.2, 0.0, 0.0, 1.0}, {0.5, 0.0}, 63 * 2 * pi, 2 * pi, 2), -0.1, 2e-3);
}

TEST(Lyapunov, HarmonicOscillatorIsNeutral) {
  EXPECT_NEAR(largest_lyapunov("harmonic", {1.3}, {1.0, 0.0}, 500.0, 1.0, 10), 0.0, 1e-2);
}

TEST(Lyapunov, AskingForItChangesNoOtherResult) {
  // The tangent vector takes no part in the step-size control: the steps, and so every other
  // result, are the plain run's bit for bit. Forced Duffing over periodic and chaotic forcing,
  // and the Lorenz attractor, each with a section, extrema and the collapse pair.
  struct Case {
    std::string model;
    std::vector<double> params, y0;
    double period;
  };
  const std::vector<Case> cases = {{"duffing", {0.1, 1.0, 0.3, 1.0, 0.1, 1.0, 7.5, 1.0}, {0.1, 0.0, 1.0, 0.5}, 2 * pi},
                                   {"lorenz", {10.0, 28.0, 8.0 / 3.0, 10.0, 28.0, 8.0 / 3.0}, {1.0, 1.0, 1.0, -3.0, 2.0, 20.0}, 0.5}};
  for (const Case& c : cases) {
    const long long n = 2;
    BatchRequest rq = sectioned_harmonic({0.0, 0.0}, c.period, 30, 40);
    rq.model = c.model;
    rq.solver.method = "rkck45";
    rq.solver.rtol = {1e-9};
    rq.solver.atol = {1e-9};
    rq.count = n;
    // [parameter][problem] and [component][problem] from per-problem lists
    const std::size_t np = c.params.size() / n, nc = c.y0.size() / n;
    rq.params.assign(c.params.size(), 0.0);
    rq.y0.assign(c.y0.size(), 0.0);
    for (std::size_t p = 0; p < static_cast<std::size_t>(n); ++p) {
      for (std::size_t k = 0; k < np; ++k) rq.params[k * n + p] = c.params[p * np + k];
      for (std::size_t k = 0; k < nc; ++k) rq.y0[k * n + p] = c.y0[p * nc + k];
    }
    rq.outputs.add(Output::sections).add(Output::period).add(Output::collapse).add(Output::maxima).add(Output::minima);
    rq.section_points = 8;
    const BatchResult plain = run_cpu(rq);
    rq.outputs.add(Output::lyapunov);
    const BatchResult tangent = run_cpu(rq);
    ASSERT_EQ(plain.get<Output::status>(), tangent.get<Output::status>()) << c.model;
    EXPECT_EQ(plain.get<Output::accepted>(), tangent.get<Output::accepted>()) << c.model;
    EXPECT_EQ(plain.get<Output::rejected>(), tangent.get<Output::rejected>()) << c.model;
    EXPECT_EQ(plain.get<Output::final_time>(), tangent.get<Output::final_time>()) << c.model;
    EXPECT_EQ(plain.get<Output::period>(), tangent.get<Output::period>()) << c.model;
    EXPECT_EQ(plain.get<Output::collapse>(), tangent.get<Output::collapse>()) << c.model;
    for (std::size_t k = 0; k < nc * n; ++k) {  // the system's rows of y, extrema (tangent rows follow)
      EXPECT_EQ(plain.get<Output::final_state>()[k], tangent.get<Output::final_state>()[k]) << c.model << " y " << k;
      EXPECT_EQ(plain.get<Output::maxima>()[k], tangent.get<Output::maxima>()[k]) << c.model << " max " << k;
      EXPECT_EQ(plain.get<Output::minima>()[k], tangent.get<Output::minima>()[k]) << c.model << " min " << k;
    }
    const std::size_t slots = 8;
    for (std::size_t s = 0; s < slots; ++s)
      for (std::size_t k = 0; k < nc; ++k)
        for (std::size_t p = 0; p < static_cast<std::size_t>(n); ++p)
          EXPECT_EQ(plain.get<Output::sections>()[(s * nc + k) * n + p], tangent.get<Output::sections>()[(s * static_cast<std::size_t>(tangent.dimension) + k) * n + p])
              << c.model << " sample " << s;
    EXPECT_TRUE(std::isfinite(tangent.get<Output::lyapunov>()[0]) && std::isfinite(tangent.get<Output::lyapunov>()[1])) << c.model;
  }
}

TEST(Lyapunov, TangentSubstepsHoldWToItsTolerance) {
  // The unforced damped oscillator decays far below the state's tolerances, so its steps grow
  // to the stability limit and w fails its test on most of them: w is then integrated again in
  // substeps that take turns with the step loop's attempts (kernels/tangent_substeps.hpp). With
  // both kinds of method (FSAL and not) the exponent at the default tangent tolerance is the
  // tightly integrated one's, the substeps were taken, and the state's steps are the plain run's.
  for (const std::string method : {"dopri5", "rkck45"}) {
    BatchRequest rq = sectioned_harmonic({0.0}, 2 * pi, 2, 18);
    rq.model = "duffing";
    rq.solver.method = method;
    rq.solver.rtol = {1e-10};
    rq.solver.atol = {1e-10};
    rq.params = {0.2, 0.0, 0.0, 1.0};
    rq.y0 = {0.5, 0.0};
    const BatchResult plain = run_cpu(rq);
    rq.outputs.add(Output::lyapunov);
    const BatchResult by_default = run_cpu(rq);
    rq.solver.tangent_tolerance = 1e-12;
    const BatchResult tight = run_cpu(rq);
    // Substeps taken: 7,638 evaluations against 6,337 (dopri5), 5,875 against 4,933 (rkck45).
    EXPECT_GT(by_default.get<Output::rhs_evaluations>()[0], 1.1 * plain.get<Output::rhs_evaluations>()[0]) << method;
    EXPECT_EQ(by_default.get<Output::accepted>(), plain.get<Output::accepted>()) << method;
    EXPECT_EQ(tight.get<Output::accepted>(), plain.get<Output::accepted>()) << method;
    const double exponent = by_default.get<Output::lyapunov>()[0], reference = tight.get<Output::lyapunov>()[0];
    EXPECT_NEAR(exponent, reference, 1e-6) << method;  // 8.8e-8 and 1.1e-7 apart
    EXPECT_NEAR(reference, -0.1, 1e-3) << method;
  }
}

TEST(Lyapunov, ModelsWithEventsAreRefused) {
  BatchRequest rq = sectioned_harmonic({1.0}, 0.5, 0, 2);
  rq.model = "bouncing_ball";
  rq.outputs.add(Output::lyapunov);
  rq.params = {9.81, 0.8};
  BatchResult r;
  EXPECT_THROW(make_cpu_backend()->run(rq, r), std::invalid_argument);
}

TEST(Multistability, CyclicShiftsOfOneOrbitAreOneAttractor) {
  // Sampled every half period, harmonic orbits are period 2. Members from (a, 0) and (-a, 0) lie
  // on one orbit, half a period apart: one attractor. Another amplitude is another orbit.
  BatchRequest rq = sectioned_harmonic({1.0, -1.0, 0.5, 1.0}, pi, 1, 8);  // one grid point, four members
  rq.outputs.add(Output::period);
  rq.section_points = 8;
  const BatchResult r = run_cpu(rq);
  ASSERT_EQ(r.get<Output::period>(), (std::vector<int>{2, 2, 2, 2}));
  const Attractors a = group_attractors(r, 4, 2, 8, 1e-6);
  EXPECT_EQ(a.count, (std::vector<int>{2}));
  EXPECT_EQ(a.index, (std::vector<int>{0, 0, 1, 0}));
  EXPECT_DOUBLE_EQ(a.share[0], 0.75);
  EXPECT_DOUBLE_EQ(a.share[1], 0.25);
  EXPECT_TRUE(std::isnan(a.share[2]));
}

}  // namespace
}  // namespace odeatlas

namespace odeatlas {
namespace {

TEST(Diagnostics, WindingNumberIsMaximaOfY1PerSectionPeriod) {
  // cos t sampled every T has T / (2 pi) maxima per period: 3 for T = 6 pi, sqrt(2) for
  // T = 2 sqrt(2) pi (counts over N periods are within one turn: 1/N); none for a state at rest.
  const int recorded = 200;
  for (const double ratio : {3.0, std::sqrt(2.0), 0.5}) {
    BatchRequest rq = sectioned_harmonic({1.0, 0.0}, 2 * pi * ratio, 7, recorded);
    rq.outputs.add(Output::winding);
    const BatchResult r = run_cpu(rq);
    EXPECT_NEAR(r.get<Output::winding>()[0], ratio, 1.0 / recorded) << "T = 2 pi x " << ratio;
    EXPECT_EQ(r.get<Output::winding>()[1], 0.0);  // x0 = 0: at rest, rounding noise counts nothing
  }
  // A damped oscillator's maxima fade below the hysteresis: it stops counting.
  BatchRequest damped = sectioned_harmonic({1.0}, 2 * pi, 0, 100);
  damped.model = "duffing";  // x'' + k x' + x + b x^3 = a cos(omega t): here k = 0.5, b = a = 0
  damped.params = {0.5, 0.0, 0.0, 1.0};
  damped.outputs.add(Output::winding);
  const BatchResult d = run_cpu(damped);
  EXPECT_LT(d.get<Output::winding>()[0], 0.5);
  EXPECT_GT(d.get<Output::winding>()[0], 0.0);
}

}  // namespace
}  // namespace odeatlas

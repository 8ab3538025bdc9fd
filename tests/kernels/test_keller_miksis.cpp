// The Keller–Miksis model against the dimensional equations (1)-(4) of the founding paper
// evaluated independently, its eigenfrequency (the "340 kHz"), its equilibrium, and RKCK45
// against a much tighter DOPRI5 at several points.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "models/keller_miksis.hpp"
#include "tests/kernels/test_support.hpp"

namespace odeatlas {
namespace {

using models::KellerMiksis;
using testing::run;
using testing::tolerances;

std::vector<double> defaults() {
  std::vector<double> p;
  for (const ParameterSpec& s : KellerMiksis::parameters) p.push_back(s.default_value);
  return p;
}

/// R'' from eq. (1) with eqs. (2)-(4), in SI units, without the paper's rearrangement: the
/// time derivative in (1) is taken by central differences of p_L(R, R') and p_inf(t), and the
/// equation, linear in R'', is solved from its residual at two values of R''.
double dimensional_acceleration(const std::vector<double>& p, double t, double R, double dR) {
  const double pa1 = p[0] * 1e5, pa2 = p[1] * 1e5, th = p[4], re = p[5] * 1e-6, pinf = p[6] * 1e5, g = p[7],
               cl = p[8], rho = p[9], pv = p[10], s = p[11], mu = p[12];
  const double w0 = KellerMiksis::omega0(p.data()), w1 = p[2] * w0, w2 = p[3] * w0;
  auto p_far = [&](double tt) { return pinf + pa1 * std::sin(w1 * tt) + pa2 * std::sin(w2 * tt + th); };
  auto p_gas = [&](double r) { return (pinf - pv + 2 * s / re) * std::pow(re / r, 3 * g); };
  auto p_liquid = [&](double r, double v) { return p_gas(r) + pv - 2 * s / r - 4 * mu * v / r; };  // eq. (3)
  auto residual = [&](double ddR) {
    const double hr = 1e-6 * R, hv = 1e-6 * std::max(1.0, std::fabs(dR)), ht = 1e-6 / w1;
    const double dpl_dt = (p_liquid(R + hr, dR) - p_liquid(R - hr, dR)) / (2 * hr) * dR +
                          (p_liquid(R, dR + hv) - p_liquid(R, dR - hv)) / (2 * hv) * ddR;
    const double dpf_dt = (p_far(t + ht) - p_far(t - ht)) / (2 * ht);
    const double lhs = (1 - dR / cl) * R * ddR + (1 - dR / (3 * cl)) * 1.5 * dR * dR;
    const double rhs = ((1 + dR / cl) * (p_liquid(R, dR) - p_far(t)) + R / cl * (dpl_dt - dpf_dt)) / rho;
    return lhs - rhs;
  };
  const double scale = w1 * w1 * re;
  const double f0 = residual(0.0), f1 = residual(scale);
  return -f0 * scale / (f1 - f0);
}

TEST(KellerMiksis, DimensionlessRhsAgreesWithTheDimensionalEquation) {
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> p = defaults();
    p[0] = 3 * u(rng);          // pa1 [bar]
    p[1] = 3 * u(rng);          // pa2
    p[2] = 0.2 + 5 * u(rng);    // omega_r1
    p[3] = 0.2 + 5 * u(rng);    // omega_r2
    p[4] = 6 * u(rng);          // theta
    p[5] = 2 + 20 * u(rng);     // r_e [um]
    const KellerMiksis m = make_model<KellerMiksis>(p.data());
    const double tau = 10 * u(rng), y1 = 0.3 + 2 * u(rng), y2 = 2 * u(rng) - 1;
    Vec<2> dy;
    m.rhs(tau, Vec<2>{{y1, y2}}, dy);
    // Back to SI: t = 2 pi tau / omega_1, R = R_E y1, R' = R_E omega_1 y2 / 2 pi, R'' = R_E (omega_1 / 2 pi)^2 y2'.
    const double re = p[5] * 1e-6, w1 = p[2] * KellerMiksis::omega0(p.data()), a = w1 / (2 * M_PI);
    const double ddR = dimensional_acceleration(p, tau / a, re * y1, re * a * y2);
    EXPECT_NEAR(dy[1], ddR / (re * a * a), 1e-6 * std::max(1.0, std::fabs(dy[1]))) << "trial " << trial;
    EXPECT_EQ(dy[0], y2);
  }
}

/// y2' of eqs. (8)-(11) as printed (N / D, with its 1/y1 terms), in long double from the
/// model's coefficients; `scale` gets the sum of the terms' magnitudes over |D|, the size
/// against which rounding is measured where N cancels.
long double printed_form(const double* cd, long double tau, long double y1, long double y2, long double& scale) {
  long double c[KellerMiksis::coefficient_count];
  for (int k = 0; k < KellerMiksis::coefficient_count; ++k) c[k] = cd[k];
  const long double pi = 3.141592653589793238462643383279502884L;
  const long double s1 = std::sin(2 * pi * tau), c1 = std::cos(2 * pi * tau);
  const long double s2 = std::sin(2 * pi * c[11] * tau + c[12]), c2 = std::cos(2 * pi * c[11] * tau + c[12]);
  const long double terms[] = {(c[0] + c[1] * y2) * std::pow(1 / y1, c[10]), -c[2] * (1 + c[9] * y2), -c[3] / y1,
                               -c[4] * y2 / y1, -(1 - c[9] * y2 / 3) * 1.5L * y2 * y2,
                               -(c[5] * s1 + c[6] * s2) * (1 + c[9] * y2), -y1 * (c[7] * c1 + c[8] * c2)};
  long double n = 0, magnitude = 0;
  for (const long double t : terms) {
    n += t;
    magnitude += std::fabs(t);
  }
  const long double d = y1 - c[9] * y1 * y2 + c[4] * c[9];
  scale = magnitude / std::fabs(d);
  return n / d;
}

TEST(KellerMiksis, RhsIsThePrintedEquationsToRounding) {
  // The kernel's form ((N y1) / (D y1), one division) against the printed one in long double,
  // over bubble radii 0.05-20 R_E, both pressure amplitudes, frequencies and phases; tau in
  // [0, 1), where the host's sin(pi x) has no phase error to speak of.
  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> u(0, 1);
  double worst = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    std::vector<double> p = defaults();
    p[0] = 3 * u(rng);
    p[1] = 3 * u(rng);
    p[2] = 0.05 + 3 * u(rng);
    p[3] = 0.05 + 3 * u(rng);
    p[4] = 6 * u(rng);
    p[5] = 1 + 9 * u(rng);
    double c[KellerMiksis::coefficient_count];
    KellerMiksis::coefficients(p.data(), c);
    const KellerMiksis m(c);
    const double tau = u(rng), y1 = std::exp(std::log(0.05) + u(rng) * std::log(400.0)), y2 = 40 * (u(rng) - 0.5);
    Vec<2> dy;
    m.rhs(tau, Vec<2>{{y1, y2}}, dy);
    long double scale = 0;
    const long double reference = printed_form(c, tau, y1, y2, scale);
    worst = std::max(worst, static_cast<double>(std::fabs(dy[1] - reference) / scale));
  }
  EXPECT_LT(worst, 2e-13);  // 4e-14 measured (the printed form in double: 7e-14)
}

TEST(KellerMiksis, EigenfrequencyIs340kHzAtTenMicrometres) {
  const std::vector<double> p = defaults();
  const double f0 = KellerMiksis::omega0(p.data()) / (2 * M_PI);
  EXPECT_NEAR(f0, 339.15e3, 0.2e3);  // the paper's "340 kHz"; the misprinted sign gives 302.7 kHz
}

TEST(KellerMiksis, EquilibriumAndUnforcedDecay) {
  std::vector<double> p = defaults();
  p[0] = 0;
  const KellerMiksis m = make_model<KellerMiksis>(p.data());
  Vec<2> dy;
  m.rhs(0.3, Vec<2>{{1.0, 0.0}}, dy);
  EXPECT_NEAR(dy[1], 0.0, 1e-12);  // R = R_E at rest is an equilibrium of the unforced bubble
  Protocol pr;
  pr.t_end = 300.0;
  const auto r = run<DormandPrince54, KellerMiksis>(p, {1.3, 0.0}, pr, tolerances<2>(1e-10, 1e-10));
  ASSERT_EQ(r.state.status, Status::completed);
  EXPECT_NEAR(r.state.y[0], 1.0, 1e-6);  // viscous and acoustic damping bring it back
  EXPECT_NEAR(r.state.y[1], 0.0, 1e-5);
}

TEST(KellerMiksis, Rkck45AgreesWithATighterDopri5) {
  struct Point {
    double pa1, pa2, wr1, wr2;
  };
  for (const Point& q : {Point{1.5, 0.0, 1.0, 1.0}, Point{0.5, 0.5, 4.0, 3.0}, Point{1.0, 0.3, 0.5, 1.0}}) {
    std::vector<double> p = defaults();
    p[0] = q.pa1;
    p[1] = q.pa2;
    p[2] = q.wr1;
    p[3] = q.wr2;
    Protocol pr;
    pr.t_end = 8.0;
    const auto a = run<CashKarp45, KellerMiksis>(p, {1.0, 0.0}, pr, tolerances<2>(1e-10, 1e-10));
    const auto ref = run<DormandPrince54, KellerMiksis>(p, {1.0, 0.0}, pr, tolerances<2>(1e-13, 1e-13));
    ASSERT_EQ(a.state.status, Status::completed);
    for (int i = 0; i < 2; ++i) EXPECT_NEAR(a.state.y[i], ref.state.y[i], 1e-7 * std::max(1.0, std::fabs(ref.state.y[i])));
  }
}

}  // namespace
}  // namespace odeatlas

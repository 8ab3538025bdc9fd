// The dual-frequency driven Keller–Miksis bubble (founding paper, Sect. 4), in the
// dimensionless form of its eqs. (8)-(11): tau = omega_1 t / 2 pi, y1 = R / R_E,
// y2 = R' 2 pi / (R_E omega_1). The coefficients C0..C12 are derived in docs/models.md from the
// dimensional eqs. (1)-(4) (two misprints of the paper corrected: C8 holds omega_2, and
// omega_0 adds the surface-tension term) and are computed once per problem, here.
#pragma once

#include <math.h>

#include "kernels/fast_math.hpp"
#include "kernels/model_traits.hpp"
#include "kernels/vec.hpp"

namespace odeatlas::models {

struct KellerMiksis {
  static constexpr const char* name = "keller_miksis";
  static constexpr const char* description =
      "dual-frequency Keller-Miksis bubble; y1 = R/R_E, y2 = dR/dt 2pi/(R_E omega_1), time in periods of omega_1";
  static constexpr int dimension = 2;
  static constexpr ParameterSpec parameters[] = {
      {"pa1", 1.5, "bar", "pressure amplitude of the first component", 0.0, HUGE_VAL},
      {"pa2", 0.0, "bar", "pressure amplitude of the second component", 0.0, HUGE_VAL},
      {"omega_r1", 1.0, "1", "angular frequency omega_1 / omega_0", 0.0, HUGE_VAL, true},
      {"omega_r2", 1.0, "1", "angular frequency omega_2 / omega_0", 0.0, HUGE_VAL, true},
      {"theta", 0.0, "rad", "phase shift of the second component", -HUGE_VAL, HUGE_VAL},
      {"r_e", 10.0, "um", "equilibrium bubble radius", 0.0, HUGE_VAL, true},
      {"p_inf", 1.0, "bar", "static ambient pressure", 0.0, HUGE_VAL, true},
      {"gamma", 1.4, "1", "polytropic exponent", 0.0, HUGE_VAL, true},
      {"c_l", 1497.3, "m/s", "sound speed of the liquid", 0.0, HUGE_VAL, true},
      {"rho_l", 997.1, "kg/m^3", "density of the liquid", 0.0, HUGE_VAL, true},
      {"p_v", 3166.8, "Pa", "vapour pressure", 0.0, HUGE_VAL},
      {"sigma", 0.072, "N/m", "surface tension", 0.0, HUGE_VAL},
      {"mu_l", 8.902e-4, "Pa s", "dynamic viscosity of the liquid", 0.0, HUGE_VAL},
  };

  /// Parameter relations no single range expresses; nullptr when the values make sense.
  static const char* invalid(const double* p) {
    return p[6] * 1e5 <= p[10] ? "p_inf must exceed the vapour pressure p_v" : nullptr;
  }

  /// The second forcing period in units of the first (T2 = omega_1 / omega_2): the global
  /// Poincaré section is lcm(1, T2) (Sect. 4.1).
  static double second_period(const double* p) { return p[2] / p[3]; }

  /// The undamped linear eigenfrequency [rad/s] of the unforced bubble (paper eq. 25 with the
  /// sign of the surface-tension term corrected): 339.15 kHz as omega_0 / 2 pi at R_E = 10 um.
  static double omega0(const double* p) {
    const double re = p[5] * 1e-6, pinf = p[6] * 1e5, g = p[7], rho = p[9], pv = p[10], s = p[11];
    return sqrt((3 * g * (pinf - pv) + 2 * (3 * g - 1) * s / re) / (rho * re * re));
  }

  /// C0..C12 (eqs. 12-24, corrected as docs/models.md says) from the physical parameters,
  /// computed once per problem on the host.
  static constexpr int coefficient_count = 13;
  static void coefficients(const double* p, double* c) {
    const double pa1 = p[0] * 1e5, pa2 = p[1] * 1e5, re = p[5] * 1e-6, pinf = p[6] * 1e5, g = p[7], cl = p[8],
                 rho = p[9], pv = p[10], s = p[11], mu = p[12];
    const double w0 = sqrt((3 * g * (pinf - pv) + 2 * (3 * g - 1) * s / re) / (rho * re * re));
    const double w1 = p[2] * w0, w2 = p[3] * w0;
    const double sc = 2 * M_PI / (re * w1);  // 2 pi / (R_E omega_1): R' = y2 / sc
    const double gas = pinf - pv + 2 * s / re;  // p_G at R = R_E, eq. (4)
    c[0] = gas / rho * sc * sc;                             // (12)
    c[1] = (1 - 3 * g) / (rho * cl) * gas * sc;             // (13)
    c[2] = (pinf - pv) / rho * sc * sc;                     // (14)
    c[3] = 2 * s / (rho * re) * sc * sc;                    // (15)
    c[4] = 4 * mu / (rho * re * re) * 2 * M_PI / w1;        // (16)
    c[5] = pa1 / rho * sc * sc;                             // (17)
    c[6] = pa2 / rho * sc * sc;                             // (18)
    c[7] = re * w1 * pa1 / (rho * cl) * sc * sc;            // (19)
    c[8] = re * w2 * pa2 / (rho * cl) * sc * sc;            // (20), with omega_2
    c[9] = re * w1 / (2 * M_PI * cl);                       // (21)
    c[10] = 3 * g;                                          // (22)
    c[11] = w2 / w1;                                        // (23)
    c[12] = p[4];                                           // (24)
  }

  double c[coefficient_count];

  ODEATLAS_HD explicit KellerMiksis(const double* coefficients) {
    for (int k = 0; k < coefficient_count; ++k) c[k] = coefficients[k];
  }

  /// Eqs. (8)-(11), as y2' = (N y1) / (D y1): N's terms in 1/y1 over the common denominator
  /// y1, so one division in all (on the GPU a division costs some 16 FMAs; dual numbers pay
  /// twice). The gas pressure's (1/y1)^C10 times y1 is y1^(1 - C10) = exp((1 - C10) log y1)
  /// (y1 > 0 on a physical orbit).
  template <class S>  // double, or Dual for the variational equation
  ODEATLAS_HD void rhs(double tau, const Vec<2, S>& y, Vec<2, S>& dy) const {
    constexpr double third = 1.0 / 3.0;  // a product, not a division by 3
    double s1, c1, s2 = 0, c2 = 0;  // sin and cos of 2 pi tau and of 2 pi C11 tau + C12
    sincos_pi(2 * tau, s1, c1);
    if (c[6] != 0 || c[8] != 0) sincos_pi(2 * c[11] * tau + c[12] * M_1_PI, s2, c2);  // pa2 = 0: single frequency
    const S compressible = 1 + c[9] * y[1];
    const S polynomial = -c[2] * compressible - (1 - c[9] * third * y[1]) * 1.5 * y[1] * y[1] -
                         (c[5] * s1 + c[6] * s2) * compressible - y[0] * (c[7] * c1 + c[8] * c2);
    const S n_y1 = (c[0] + c[1] * y[1]) * positive_power(y[0], 1 - c[10]) + polynomial * y[0] - (c[3] + c[4] * y[1]);
    const S d_y1 = (y[0] - c[9] * y[0] * y[1] + c[4] * c[9]) * y[0];
    dy[0] = y[1];
    dy[1] = n_y1 / d_y1;
  }
};

}  // namespace odeatlas::models

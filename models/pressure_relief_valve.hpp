// The pressure relief valve with impacts on its seat (Hős & Champneys; the founding paper's
// Sect. 6, eqs. 30-35), dimensionless: y1 valve displacement (0 = on the seat), y2 its
// velocity, y3 the reservoir pressure.
#pragma once

#include <math.h>

#include "kernels/model_traits.hpp"
#include "kernels/vec.hpp"

namespace odeatlas::models {

struct PressureReliefValve {
  static constexpr const char* name = "pressure_relief_valve";
  static constexpr const char* description = "pressure relief valve with seat impacts (Hegedus et al. 2020, eqs. 30-35)";
  static constexpr int dimension = 3;
  static constexpr ParameterSpec parameters[] = {
      {"kappa", 1.25, "1", "damping coefficient", 0.0, HUGE_VAL},
      {"delta", 10.0, "1", "spring precompression", -HUGE_VAL, HUGE_VAL},
      {"beta", 20.0, "1", "compressibility parameter", 0.0, HUGE_VAL, true},
      {"q", 0.3, "1", "dimensionless flow rate", 0.0, HUGE_VAL},
      {"r", 0.8, "1", "Newtonian coefficient of restitution", 0.0, 1.0},
  };
  static constexpr EventSpec events[] = {
      {"impact", Direction::falling, "y1 falls through 0 (the seat); affect y2 -> -r y2 (eq. 34)", true, true},
      {"turn", Direction::rising, "y2 rises through 0: a minimum of y1 (a grazing when y1 ~ 0); no affect", false, true},
  };

  double kappa, delta, beta, q, r;

  ODEATLAS_HD explicit PressureReliefValve(const double* p)
      : kappa(p[0]), delta(p[1]), beta(p[2]), q(p[3]), r(p[4]) {}

  template <class S>  // double, or Dual for the variational equation
  ODEATLAS_HD void rhs(double, const Vec<3, S>& y, Vec<3, S>& dy) const {
    dy[0] = y[1];                               // (30)
    dy[1] = -kappa * y[1] - (y[0] + delta) + y[2];  // (31)
    dy[2] = beta * (q - y[0] * sqrt(y[2]));     // (32)
  }
  ODEATLAS_HD double event(int e, double, const Vec<3>& y) const { return e == 0 ? y[0] : y[1]; }
  ODEATLAS_HD void affect(int e, double, Vec<3>& y) const {
    if (e == 0) y[1] = -r * y[1];  // (33)-(35): y1 and y3 unchanged
  }
};

}  // namespace odeatlas::models

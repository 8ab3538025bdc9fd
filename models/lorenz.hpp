// The Lorenz system (E.N. Lorenz, J. Atmos. Sci. 20 (1963) 130).
#pragma once

#include "kernels/model_traits.hpp"
#include "kernels/vec.hpp"

namespace odeatlas::models {

struct Lorenz {
  static constexpr const char* name = "lorenz";
  static constexpr const char* description = "Lorenz system; chaotic at sigma=10, rho=28, beta=8/3";
  static constexpr int dimension = 3;
  static constexpr ParameterSpec parameters[] = {
      {"sigma", 10.0, "1", "Prandtl number"},
      {"rho", 28.0, "1", "Rayleigh number (relative)"},
      {"beta", 8.0 / 3.0, "1", "aspect-ratio factor"},
  };

  double sigma, rho, beta;

  ODEATLAS_HD explicit Lorenz(const double* p) : sigma(p[0]), rho(p[1]), beta(p[2]) {}

  template <class S>  // double, or Dual for the variational equation
  ODEATLAS_HD void rhs(double, const Vec<3, S>& y, Vec<3, S>& dy) const {
    dy[0] = sigma * (y[1] - y[0]);
    dy[1] = y[0] * (rho - y[2]) - y[1];
    dy[2] = y[0] * y[1] - beta * y[2];
  }
};

}  // namespace odeatlas::models

// The harmonic oscillator y1'' = -omega^2 y1: the exact solution makes it the convergence oracle.
#pragma once

#include "kernels/model_traits.hpp"
#include "kernels/vec.hpp"

namespace odeatlas::models {

struct Harmonic {
  static constexpr const char* name = "harmonic";
  static constexpr const char* description = "harmonic oscillator y1' = y2, y2' = -omega^2 y1";
  static constexpr int dimension = 2;
  static constexpr ParameterSpec parameters[] = {
      {"omega", 1.0, "rad/time", "angular frequency"},
  };

  double omega;

  ODEATLAS_HD explicit Harmonic(const double* p) : omega(p[0]) {}

  template <class S>  // double, or Dual for the variational equation
  ODEATLAS_HD void rhs(double, const Vec<2, S>& y, Vec<2, S>& dy) const {
    dy[0] = y[1];
    dy[1] = -omega * omega * y[0];
  }
};

}  // namespace odeatlas::models

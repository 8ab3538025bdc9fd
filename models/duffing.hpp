// The forced Duffing oscillator x'' + k x' + x + b x^3 = a cos(omega t), with y1 = x, y2 = x'.
#pragma once

#include <math.h>

#include "kernels/model_traits.hpp"
#include "kernels/vec.hpp"

namespace odeatlas::models {

struct Duffing {
  static constexpr const char* name = "duffing";
  static constexpr const char* description = "forced Duffing oscillator x'' + k x' + x + b x^3 = a cos(omega t)";
  static constexpr int dimension = 2;
  static constexpr ParameterSpec parameters[] = {
      {"k", 0.2, "1/time", "damping coefficient"},
      {"b", 1.0, "1", "cubic stiffness"},
      {"a", 0.3, "1", "forcing amplitude"},
      {"omega", 1.0, "rad/time", "forcing angular frequency"},
  };

  double k, b, a, omega;

  ODEATLAS_HD explicit Duffing(const double* p) : k(p[0]), b(p[1]), a(p[2]), omega(p[3]) {}

  template <class S>  // double, or Dual for the variational equation
  ODEATLAS_HD void rhs(double t, const Vec<2, S>& y, Vec<2, S>& dy) const {
    dy[0] = y[1];
    dy[1] = a * cos(omega * t) - k * y[1] - y[0] - b * y[0] * y[0] * y[0];
  }
};

}  // namespace odeatlas::models

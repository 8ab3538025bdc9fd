// The Rössler system (O.E. Rössler, Phys. Lett. A 57 (1976) 397), as a model file: a model
// header outside odeatlas's tree, compiled when a job names it (docs/models.md, "Model files").
#pragma once

#include "kernels/model_traits.hpp"
#include "kernels/vec.hpp"

namespace odeatlas::models {

struct Rossler {
  static constexpr const char* name = "rossler";
  static constexpr const char* description = "Roessler system; a chaotic band at a = b = 0.2, c = 5.7";
  static constexpr int dimension = 3;
  static constexpr ParameterSpec parameters[] = {
      {"a", 0.2, "1", "feedback of y2 on itself"},
      {"b", 0.2, "1", "constant drive of y3"},
      {"c", 5.7, "1", "threshold of the y3 spike"},
  };

  double a, b, c;

  ODEATLAS_HD explicit Rossler(const double* p) : a(p[0]), b(p[1]), c(p[2]) {}

  template <class S>  // double, or Dual for the variational equation (Lyapunov exponents)
  ODEATLAS_HD void rhs(double, const Vec<3, S>& y, Vec<3, S>& dy) const {
    dy[0] = -y[1] - y[2];
    dy[1] = y[0] + a * y[1];
    dy[2] = b + y[2] * (y[0] - c);
  }
};

}  // namespace odeatlas::models

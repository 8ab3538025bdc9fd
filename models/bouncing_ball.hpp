// A ball bouncing on the floor y1 = 0 under gravity, with restitution coefficient r.
#pragma once

#include "kernels/model_traits.hpp"
#include "kernels/vec.hpp"

namespace odeatlas::models {

struct BouncingBall {
  static constexpr const char* name = "bouncing_ball";
  static constexpr const char* description = "ball under gravity, y1 height, y2 velocity, impacts at y1 = 0";
  static constexpr int dimension = 2;
  static constexpr ParameterSpec parameters[] = {
      {"g", 9.81, "m/s^2", "gravitational acceleration"},
      {"r", 0.8, "1", "coefficient of restitution", 0.0, 1.0},
  };
  static constexpr EventSpec events[] = {
      {"impact", Direction::falling, "y1 falls through 0; affect y2 -> -r y2", true, true},
  };

  double g, r;

  ODEATLAS_HD explicit BouncingBall(const double* p) : g(p[0]), r(p[1]) {}

  template <class S>  // double, or Dual for the variational equation
  ODEATLAS_HD void rhs(double, const Vec<2, S>& y, Vec<2, S>& dy) const {
    dy[0] = y[1];
    dy[1] = -g;
  }
  ODEATLAS_HD double event(int, double, const Vec<2>& y) const { return y[0]; }
  /// Newton's impact law.
  ODEATLAS_HD void affect(int, double, Vec<2>& y) const { y[1] = -r * y[1]; }
};

}  // namespace odeatlas::models

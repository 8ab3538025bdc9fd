// The classic fourth-order Runge-Kutta method (fixed step, no error estimate).
#pragma once

#include "kernels/hd.hpp"

namespace odeatlas {

struct Rk4 {
  static constexpr const char* name = "rk4";
  static constexpr const char* cxx_type = "odeatlas::Rk4";  // for kernels named at run time (NVRTC)
  static constexpr int stages = 4;
  static constexpr int order = 4;
  static constexpr bool adaptive = false;  // no embedded estimate: steps are fixed
  static constexpr int error_order = 0;    // unused: there is no error control
  static constexpr bool fsal = false;
  static constexpr bool native_dense_output = false;

  ODEATLAS_HD static constexpr double c(int i) {
    constexpr double t[4] = {0.0, 0.5, 0.5, 1.0};
    return t[i];
  }
  ODEATLAS_HD static constexpr double a(int i, int j) {
    constexpr double t[4][4] = {{0, 0, 0, 0}, {0.5, 0, 0, 0}, {0, 0.5, 0, 0}, {0, 0, 1.0, 0}};
    return t[i][j];
  }
  ODEATLAS_HD static constexpr double b(int i) {
    constexpr double t[4] = {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6};
    return t[i];
  }
  ODEATLAS_HD static constexpr double e(int) { return 0.0; }
};

}  // namespace odeatlas

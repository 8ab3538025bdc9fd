// Cash-Karp 4(5) "RKCK45" (J.R. Cash, A.H. Karp, ACM TOMS 16 (1990) 201), the founding paper's method.
#pragma once

#include "kernels/hd.hpp"

namespace odeatlas {

/// Propagates the fifth-order solution; the embedded fourth-order one gives the error estimate.
struct CashKarp45 {
  static constexpr const char* name = "rkck45";
  static constexpr const char* cxx_type = "odeatlas::CashKarp45";  // for kernels named at run time (NVRTC)
  static constexpr int stages = 6;
  static constexpr int order = 5;
  static constexpr int error_order = 4;  // the step-size exponent is 1/(error_order+1)
  static constexpr bool adaptive = true;
  static constexpr bool fsal = false;
  static constexpr bool native_dense_output = false;  // Hermite cubic from (y0, f0, y1, f1)

  ODEATLAS_HD static constexpr double c(int i) {
    constexpr double t[6] = {0.0, 1.0 / 5, 3.0 / 10, 3.0 / 5, 1.0, 7.0 / 8};
    return t[i];
  }
  ODEATLAS_HD static constexpr double a(int i, int j) {
    constexpr double t[6][6] = {
        {0, 0, 0, 0, 0, 0},
        {1.0 / 5, 0, 0, 0, 0, 0},
        {3.0 / 40, 9.0 / 40, 0, 0, 0, 0},
        {3.0 / 10, -9.0 / 10, 6.0 / 5, 0, 0, 0},
        {-11.0 / 54, 5.0 / 2, -70.0 / 27, 35.0 / 27, 0, 0},
        {1631.0 / 55296, 175.0 / 512, 575.0 / 13824, 44275.0 / 110592, 253.0 / 4096, 0}};
    return t[i][j];
  }
  /// Fifth-order weights (the propagated solution).
  ODEATLAS_HD static constexpr double b(int i) {
    constexpr double t[6] = {37.0 / 378, 0, 250.0 / 621, 125.0 / 594, 0, 512.0 / 1771};
    return t[i];
  }
  /// Error weights: fifth-order minus embedded fourth-order weights.
  ODEATLAS_HD static constexpr double e(int i) {
    constexpr double t[6] = {37.0 / 378 - 2825.0 / 27648, 0, 250.0 / 621 - 18575.0 / 48384,
                             125.0 / 594 - 13525.0 / 55296, -277.0 / 14336, 512.0 / 1771 - 1.0 / 4};
    return t[i];
  }
};

}  // namespace odeatlas

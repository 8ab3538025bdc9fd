// Dormand-Prince 5(4) "DOPRI5" (J.R. Dormand, P.J. Prince, J. Comput. Appl. Math. 6 (1980) 19),
// with the fourth-order continuous extension of Hairer, Norsett & Wanner, Solving ODEs I, II.6.
#pragma once

#include "kernels/hd.hpp"

namespace odeatlas {

struct DormandPrince54 {
  static constexpr const char* name = "dopri5";
  static constexpr const char* cxx_type = "odeatlas::DormandPrince54";  // for kernels named at run time (NVRTC)
  static constexpr int stages = 7;
  static constexpr int order = 5;
  static constexpr int error_order = 4;
  static constexpr bool adaptive = true;
  static constexpr bool fsal = true;  // stage 7 is f(t+h, y_new): the next step's first stage
  static constexpr bool native_dense_output = true;

  ODEATLAS_HD static constexpr double c(int i) {
    constexpr double t[7] = {0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1.0, 1.0};
    return t[i];
  }
  ODEATLAS_HD static constexpr double a(int i, int j) {
    constexpr double t[7][7] = {
        {0, 0, 0, 0, 0, 0, 0},
        {1.0 / 5, 0, 0, 0, 0, 0, 0},
        {3.0 / 40, 9.0 / 40, 0, 0, 0, 0, 0},
        {44.0 / 45, -56.0 / 15, 32.0 / 9, 0, 0, 0, 0},
        {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729, 0, 0, 0},
        {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656, 0, 0},
        {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84, 0}};
    return t[i][j];
  }
  ODEATLAS_HD static constexpr double b(int i) {
    constexpr double t[7] = {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84, 0};
    return t[i];
  }
  ODEATLAS_HD static constexpr double e(int i) {
    constexpr double t[7] = {71.0 / 57600, 0, -71.0 / 16695, 71.0 / 1920,
                             -17253.0 / 339200, 22.0 / 525, -1.0 / 40};
    return t[i];
  }
  /// Coefficients d_i of the continuous extension (Hairer's dopri5 "contd5").
  ODEATLAS_HD static constexpr double d(int i) {
    constexpr double t[7] = {-12715105075.0 / 11282082432.0, 0, 87487479700.0 / 32700410799.0,
                             -10690763975.0 / 1880347072.0, 701980252875.0 / 199316789632.0,
                             -1453857185.0 / 822651844.0, 69997945.0 / 29380423.0};
    return t[i];
  }
};

}  // namespace odeatlas

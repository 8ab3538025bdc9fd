// One generic explicit Runge-Kutta engine: any method given as a Butcher tableau type runs here.
#pragma once

#include "kernels/hd.hpp"
#include "kernels/vec.hpp"

namespace odeatlas {

/// Stage derivatives of one attempted step; k[0] = f(t, y) must be set before an attempt.
template <class Method, int N>
struct Stages {
  Vec<N> k[Method::stages];
};

/// Attempts one step of size h from (t, y): fills stages k[1..s-1], the propagated solution
/// y_new and, for embedded pairs, the local error estimate err = h * sum_j e_j k_j.
/// For FSAL methods the last stage is evaluated at (t + h, y_new) and becomes the next k[0].
/// Returns the number of right-hand-side evaluations made.
template <class Method, class Model, int N>
ODEATLAS_HD int rk_attempt(const Model& model, double t, const Vec<N>& y, double h,
                           Stages<Method, N>& st, Vec<N>& y_new, Vec<N>& err) {
  constexpr int S = Method::stages;
  ODEATLAS_UNROLL
  for (int s = 1; s < S; ++s) {
    Vec<N> arg;
    ODEATLAS_UNROLL
    for (int i = 0; i < N; ++i) {
      double acc = 0.0;
      ODEATLAS_UNROLL
      for (int j = 0; j < s; ++j)
        if (Method::a(s, j) != 0.0) acc += Method::a(s, j) * st.k[j][i];
      arg[i] = y[i] + h * acc;
    }
    if (Method::fsal && s == S - 1) y_new = arg;  // the last row of A is b
    model.rhs(t + Method::c(s) * h, arg, st.k[s]);
  }
  if (!Method::fsal) {
    ODEATLAS_UNROLL
    for (int i = 0; i < N; ++i) {
      double acc = 0.0;
      ODEATLAS_UNROLL
      for (int j = 0; j < S; ++j)
        if (Method::b(j) != 0.0) acc += Method::b(j) * st.k[j][i];
      y_new[i] = y[i] + h * acc;
    }
  }
  if (Method::adaptive) {
    ODEATLAS_UNROLL
    for (int i = 0; i < N; ++i) {
      double acc = 0.0;
      ODEATLAS_UNROLL
      for (int j = 0; j < S; ++j)
        if (Method::e(j) != 0.0) acc += Method::e(j) * st.k[j][i];
      err[i] = h * acc;
    }
  }
  return S - 1;
}

}  // namespace odeatlas

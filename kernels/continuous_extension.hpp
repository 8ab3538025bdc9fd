// The solution between the two ends of an accepted step, for event location without extra steps.
#pragma once

#include "kernels/hd.hpp"
#include "kernels/rk_engine.hpp"
#include "kernels/vec.hpp"

namespace odeatlas {

/// Evaluates y(t0 + theta h), theta in [0, 1]. Methods with their own continuous extension
/// (DOPRI5: fourth order) use it; the others use the cubic Hermite interpolant through
/// (y0, f0) and (y1, f1), whose local error is O(h^4).
template <class Method, int N>
struct ContinuousExtension {
  const Vec<N>& y0;
  const Vec<N>& y1;
  const Vec<N>& f0;
  const Vec<N>& f1;
  const Stages<Method, N>& stages;
  double h;

  ODEATLAS_HD void eval(double theta, Vec<N>& out) const {
    const double u = 1.0 - theta;
    ODEATLAS_UNROLL
    for (int i = 0; i < N; ++i) {
      const double dy = y1[i] - y0[i];
      const double r3 = h * f0[i] - dy;
      const double r4 = dy - h * f1[i] - r3;
      double r5 = 0.0;
      if constexpr (Method::native_dense_output) {
        ODEATLAS_UNROLL
        for (int j = 0; j < Method::stages; ++j)
          if (Method::d(j) != 0.0) r5 += Method::d(j) * stages.k[j][i];
        r5 *= h;
      }
      // Hairer's nested form; with r5 = 0 it is exactly the cubic Hermite interpolant.
      out[i] = y0[i] + theta * (dy + u * (r3 + theta * (r4 + u * r5)));
    }
  }
};

}  // namespace odeatlas

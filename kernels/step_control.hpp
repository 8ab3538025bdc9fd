// Step-size control for embedded pairs: the error norm, acceptance, and the next step's size.
#pragma once

#include <math.h>

#include "kernels/hd.hpp"
#include "kernels/vec.hpp"

namespace odeatlas {

/// The controller's constants, all settable from a job (`[solver]` keys of the same names).
struct StepControl {
  double safety = 0.9;         ///< fraction of the optimal step actually taken
  double min_growth = 0.2;     ///< a step shrinks by at most this factor after a rejection
  double max_growth = 5.0;     ///< a step grows by at most this factor after an acceptance
  double min_step = 1e-13;     ///< a proposed step below this ends the problem (step_underflow)
  double max_step = 1e300;     ///< no step is longer than this
  double initial_step = 1e-2;  ///< the first step of a problem (later phases carry theirs over)
};

/// Per-component tolerances: a component's error must stay below atol_i + rtol_i * |y_i|.
template <int N>
struct Tolerances {
  Vec<N> rtol;
  Vec<N> atol;
};

/// Scaled error in the maximum norm, max_i |err_i| / (atol_i + rtol_i * max(|y_i|, |y_new_i|));
/// a step is accepted when it is at most 1. Non-finite input gives a non-finite norm. The
/// largest ratio is found by cross-multiplying, so there is one division, not one per component.
template <int N>
ODEATLAS_HD double error_norm(const Vec<N>& y, const Vec<N>& y_new, const Vec<N>& err, const Tolerances<N>& tol) {
  double top = 0.0, bottom = 1.0;  // the largest ratio so far is top / bottom
  bool finite = true;
  ODEATLAS_UNROLL
  for (int i = 0; i < N; ++i) {
    const double scale = tol.atol[i] + tol.rtol[i] * max_value(abs_value(y[i]), abs_value(y_new[i]));
    const double e = abs_value(err[i]);
    finite = finite && is_finite(e) && is_finite(scale);
    if (e * bottom > top * scale) {
      top = e;
      bottom = scale;
    }
  }
  return finite ? top / bottom : NAN;
}

/// norm^(-1/K) for norm in [1e-30, 1e30]: a single-precision seed refined by one Newton step for
/// y^-K = norm in double precision (relative error about 1e-13 — a step-size heuristic needs far
/// less), on the GPU a few instructions of each pipe instead of a double pow or exp and log.
template <int K>
ODEATLAS_HD double inverse_root(double norm) {
  double y = static_cast<double>(powf(static_cast<float>(norm), -1.0f / K));
  double yk = y;
  ODEATLAS_UNROLL
  for (int i = 1; i < K; ++i) yk *= y;
  return y * ((K + 1) - norm * yk) / K;
}

/// The factor by which to multiply the step that produced `norm`: safety * norm^(-1/(q+1)),
/// clamped to [min_growth, max_growth]; after a rejection it never exceeds 1. Norms beyond
/// [1e-30, 1e30] (where the single-precision seed would under- or overflow) take exp and log.
template <int ErrorOrder>
ODEATLAS_HD double step_factor(double norm, bool accepted, const StepControl& c) {
  constexpr int K = ErrorOrder + 1;
  double f = c.max_growth;
  if (norm >= 1e-30 && norm <= 1e30) f = c.safety * inverse_root<K>(norm);
  else if (norm > 0.0) f = c.safety * exp(log(norm) * (-1.0 / K));
  f = min_value(c.max_growth, max_value(c.min_growth, f));
  if (!accepted) f = min_value(f, 1.0);
  return f;
}

}  // namespace odeatlas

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
  /// The power in step_factor in double precision (exp and log) instead of single.
  bool double_precision_factor = false;
};

/// x^p in single precision, for x >= 0 (0 and +inf give the limits): on the GPU two
/// special-function instructions, where double exp and log cost some 80 FP64 operations.
ODEATLAS_HD double single_precision_power(double x, float p) {
#if defined(__CUDA_ARCH__)
  return static_cast<double>(__powf(static_cast<float>(x), p));
#else
  return static_cast<double>(powf(static_cast<float>(x), p));
#endif
}

/// Per-component tolerances: a component's error must stay below atol_i + rtol_i * |y_i|.
template <int N>
struct Tolerances {
  Vec<N> rtol;
  Vec<N> atol;
};

/// Scaled error in the maximum norm, max_i |err_i| / (atol_i + rtol_i * max(|y_i|, |y_new_i|))
/// over the first Count components (a variational run: the system's own, kernels/
/// tangent_substeps.hpp); a step is accepted when it is at most 1. Non-finite input gives a
/// non-finite norm.
template <int N, int Count = N>
ODEATLAS_HD double error_norm(const Vec<N>& y, const Vec<N>& y_new, const Vec<N>& err,
                              const Tolerances<N>& tol) {
  static_assert(Count <= N, "the first Count of N components");
  double norm = 0.0;
  ODEATLAS_UNROLL
  for (int i = 0; i < Count; ++i) {
    const double scale = tol.atol[i] + tol.rtol[i] * max_value(abs_value(y[i]), abs_value(y_new[i]));
    const double r = abs_value(err[i]) / scale;
    norm = (r > norm || !is_finite(r)) ? r : norm;
  }
  return norm;
}

/// The factor by which to multiply the step that produced `norm`: safety * norm^(-1/(q+1)),
/// clamped to [min_growth, max_growth]; after a rejection it never exceeds 1. The factor is a
/// heuristic (safety 0.9 is one): the power in single precision, within 1e-6 of the exact one,
/// moves a step by as much, which changes no step's acceptance test; once per attempt it is
/// on the GPU a large part of a cheap right-hand side's step (docs/performance.md).
/// double_precision_factor: exp(-log(norm) / (q + 1)) in double, a third of pow's cost.
template <int ErrorOrder>
ODEATLAS_HD double step_factor(double norm, bool accepted, const StepControl& c) {
  double f = c.max_growth;
  if (norm > 0.0)
    f = c.safety * (c.double_precision_factor ? exp(log(norm) * (-1.0 / (ErrorOrder + 1)))
                                              : single_precision_power(norm, -1.0f / (ErrorOrder + 1)));
  f = min_value(c.max_growth, max_value(c.min_growth, f));
  if (!accepted) f = min_value(f, 1.0);
  return f;
}

}  // namespace odeatlas

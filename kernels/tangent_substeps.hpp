// The tangent vector of a variational run, to its own tolerance, on the steps of the system.
// The steps of a variational run are chosen by the error of the system's own components alone,
// so they are the plain run's and asking for a Lyapunov exponent changes no other result. The
// tangent vector w then needs its own error test: where the system's error allows long steps
// (a state decayed far below its tolerances) w, of unit size, would be integrated with an
// unchecked error. After each accepted step, the embedded estimate of w's error is compared with
// its tolerance, relative to |w| (w's scale is arbitrary); where it fails, w alone is integrated
// again over the step in adaptive substeps of the same method, its Jacobian taken along the
// state's cubic Hermite interpolant (local error O(h^4) on the state, of the order of the
// system's own tolerance).
#pragma once

#include "kernels/hd.hpp"
#include "kernels/rk_engine.hpp"
#include "kernels/step_control.hpp"
#include "kernels/tangent.hpp"
#include "kernels/vec.hpp"

namespace odeatlas {

/// A variational model whose state part follows the cubic Hermite interpolant of one step
/// (t0, y0, f0) -> (t0 + h, y1, f1): its right-hand side moves w (and L) only.
template <class Model>
struct TangentAlongStep {
  static constexpr int N = Model::inner_dimension, D = Model::dimension;
  const Model& model;
  double t0, h;
  const Vec<D>& y0;
  const Vec<D>& y1;
  const Vec<D>& f0;
  const Vec<D>& f1;
  ODEATLAS_HD void rhs(double t, const Vec<D>& v, Vec<D>& dv) const {
    const double theta = (t - t0) / h, u = 1.0 - theta;
    Vec<D> arg = v;
    ODEATLAS_UNROLL
    for (int i = 0; i < N; ++i) {
      const double dy = y1[i] - y0[i], r3 = h * f0[i] - dy, r4 = dy - h * f1[i] - r3;
      arg[i] = y0[i] + theta * (dy + u * (r3 + theta * r4));
    }
    model.rhs(t, arg, dv);
    ODEATLAS_UNROLL
    for (int i = 0; i < N; ++i) dv[i] = 0.0;
  }
};

/// The tolerance of the tangent vector relative to its size: the smallest of the larger of the
/// relative and absolute tolerances of w's components (make_settings gives them the system's).
template <class Model>
ODEATLAS_HD double tangent_tolerance(const Tolerances<Model::dimension>& tol) {
  constexpr int N = Model::inner_dimension;
  double out = HUGE_VAL;
  ODEATLAS_UNROLL
  for (int i = N; i < 2 * N; ++i) out = min_value(out, max_value(tol.rtol[i], tol.atol[i]));
  return out;
}

/// w's estimated error relative to its tolerance times its size, max-norm.
template <class Model>
ODEATLAS_HD double tangent_error(const Vec<Model::dimension>& v, const Vec<Model::dimension>& v_new,
                                 const Vec<Model::dimension>& err, double tolerance) {
  constexpr int N = Model::inner_dimension;
  double size = 0.0, worst = 0.0;
  ODEATLAS_UNROLL
  for (int i = 0; i < N; ++i) {
    size = max_value(size, max_value(abs_value(v[N + i]), abs_value(v_new[N + i])));
    worst = max_value(worst, abs_value(err[N + i]));
  }
  return worst / (tolerance * size);
}

/// w alone over the step (t, y, f) -> (t + h, y_new, f_new) in adaptive substeps, starting from
/// the step's own error ratio e > 1: replaces w in y_new and its derivative in f_new. Out of line
/// on the GPU: the rarely taken substeps' registers stay out of the time loop's.
template <class Method, class Model>
ODEATLAS_HD_OUT_OF_LINE long long integrate_tangent_in_substeps(const Model& m, double t, double h, const Vec<Model::dimension>& y,
                                                               Vec<Model::dimension>& y_new, const Vec<Model::dimension>& f,
                                                               Vec<Model::dimension>& f_new, double e, double tolerance,
                                                               const StepControl& ctl, Stages<Method, Model::dimension>& st) {
  constexpr int N = Model::inner_dimension, D = Model::dimension;
  constexpr double smallest_substep = 1e-6;  ///< of the step: below it a substep is accepted as it is
  const TangentAlongStep<Model> along{m, t, h, y, y_new, f, f_new};
  long long evaluations = 0;
  Vec<D> v = y;
  along.rhs(t, v, st.k[0]);
  ++evaluations;
  double tau = 0.0, sigma = h * step_factor<Method::error_order>(e, false, ctl);
  for (;;) {
    const bool last = !(sigma * (1.0 + 1e-12) < h - tau);
    if (last) sigma = h - tau;
    Vec<D> v_new, e_sub;
    evaluations += rk_attempt<Method>(along, t + tau, v, sigma, st, v_new, e_sub);
    const double es = tangent_error<Model>(v, v_new, e_sub, tolerance);
    if (es > 1.0 && sigma > smallest_substep * h && is_finite(es)) {
      sigma *= step_factor<Method::error_order>(es, false, ctl);
      continue;
    }
    v = v_new;
    if (last) break;
    tau += sigma;
    if constexpr (Method::fsal) {
      st.k[0] = st.k[Method::stages - 1];
    } else {
      along.rhs(t + tau, v, st.k[0]);
      ++evaluations;
    }
    sigma = min_value(sigma * step_factor<Method::error_order>(es, true, ctl), h);
  }
  Vec<D> g;
  ODEATLAS_UNROLL
  for (int i = 0; i < N; ++i) y_new[N + i] = v[N + i];
  m.rhs(t + h, y_new, g);
  ++evaluations;
  ODEATLAS_UNROLL
  for (int i = 0; i < N; ++i) f_new[N + i] = g[N + i];
  return evaluations;
}

/// After an accepted step (t, y, f) -> (t + h, y_new, f_new) with error estimate `err`: where
/// w's error fails its test, replaces w in y_new (and its derivative in f_new) by w integrated
/// over the step in substeps; the system's part of y_new and f_new is left as it is, bit for bit.
/// `st` is work space. Returns the right-hand-side evaluations made (0: w was accurate enough).
template <class Method, class Model>
ODEATLAS_HD long long keep_tangent_accurate(const Model& m, double t, double h, const Vec<Model::dimension>& y,
                                            Vec<Model::dimension>& y_new, const Vec<Model::dimension>& f,
                                            Vec<Model::dimension>& f_new, const Vec<Model::dimension>& err,
                                            double tolerance, const StepControl& ctl, Stages<Method, Model::dimension>& st) {
  const double e = tangent_error<Model>(y, y_new, err, tolerance);
  if (!(e > 1.0)) return 0;
  return integrate_tangent_in_substeps<Method>(m, t, h, y, y_new, f, f_new, e, tolerance, ctl, st);
}

}  // namespace odeatlas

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

#include <type_traits>

#include "kernels/hd.hpp"
#include "kernels/problem_state.hpp"
#include "kernels/settings.hpp"
#include "kernels/step_control.hpp"
#include "kernels/tangent.hpp"
#include "kernels/vec.hpp"

namespace odeatlas {

/// The system's own components of a variational run's vector (y of y, w, L).
template <class Model>
ODEATLAS_HD Vec<Model::inner_dimension> system_part(const Vec<Model::dimension>& v) {
  Vec<Model::inner_dimension> out;
  ODEATLAS_UNROLL
  for (int i = 0; i < Model::inner_dimension; ++i) out[i] = v[i];
  return out;
}

/// The smallest substep, relative to its step: below it a substep is accepted as it is.
constexpr double smallest_substep = 1e-6;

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

/// A step whose tangent vector failed its test, integrated again in substeps that take turns
/// with the step loop's own attempts: each turn of the loop makes one attempt, a step or a
/// substep, through one call of the method (LoopRhs). On the GPU a lane re-integrating w thus
/// runs the same attempt as its warp's other lanes, instead of holding them at a branch while
/// all of its substeps run (the nested form, an out-of-line call inside the step: on an H100
/// 3.2x the kernel time at 1e-9, and, compiled in beside this one, 1.55x even where w hardly
/// substeps: docs/performance.md, 2026-12-22). The problem's
/// t, the state part of its y and its f stay the step's start until the pass ends, while w
/// advances in its y; its h is already the step after this one. What else the step's end
/// needs waits here, as little as can be (the time loop's registers are the kernel's scarcest
/// resource): the state part of the step's end and of its derivative, and how its time was set.
template <class Model>
struct TangentPass {
  static constexpr int N = Model::inner_dimension, D = Model::dimension;
  bool active = false;
  bool last = false;           ///< the substep in hand reaches the step's end
  bool clipped = false;        ///< the step was cut to land on its target ...
  bool sample_target = false;  ///< ... a section sample (else the end of the run)
  double h = 0.0;              ///< the step, from the problem's t
  double tau = 0.0;            ///< w has reached t + tau
  double sigma = 0.0;          ///< the substep in hand
  Vec<N> y1{}, f1{};           ///< the state part of the step's end and of its derivative

  /// Starts the pass over the accepted step (t, y, f) -> (., y_end, f_end) of size `step`,
  /// whose w failed its test with ratio e. The first substep's first stage is f with its state
  /// part zero (along the step at its start, the model's right-hand side is f): first_stage.
  template <class Method>
  ODEATLAS_HD void begin(double step, const Vec<D>& y_end, const Vec<D>& f_end, bool was_clipped, bool to_sample,
                         double e, const StepControl& ctl) {
    active = true;
    h = step;
    tau = 0.0;
    sigma = step * step_factor<Method::error_order>(e, false, ctl);
    clipped = was_clipped;
    sample_target = to_sample;
    y1 = system_part<Model>(y_end);
    f1 = system_part<Model>(f_end);
  }

  /// The first stage of the substep in hand from the problem's f: during the pass its state
  /// part is the step's start derivative (which place_on_step needs) and its w part w's
  /// derivative where w has reached (the step's start's, then keep_first_stage's).
  ODEATLAS_HD static Vec<D> first_stage(const Vec<D>& f) {
    Vec<D> k0 = f;
    ODEATLAS_UNROLL
    for (int i = 0; i < N; ++i) k0[i] = 0.0;
    return k0;
  }
  /// A substep taken short of the step's end: w's derivative there, g (evaluated along the
  /// step), becomes w's part of the problem's f for the next substep's first stage.
  ODEATLAS_HD static void keep_first_stage(const Vec<D>& g, Vec<D>& f) {
    ODEATLAS_UNROLL
    for (int i = N; i < D; ++i) f[i] = g[i];
  }

  /// The substep to attempt from t + tau: sigma, or the rest of the step when sigma would reach
  /// its end (`last`).
  ODEATLAS_HD double next_substep() {
    last = !(sigma * (1.0 + 1e-12) < h - tau);
    if (last) sigma = h - tau;
    return sigma;
  }
  /// Whether the substep in hand, of error ratio es, is taken; if not, sigma shrinks for the next
  /// try. A taken one moves tau on (unless it was the last) and chooses the next sigma.
  template <class Method>
  ODEATLAS_HD bool judge(double es, const StepControl& ctl) {
    if (es > 1.0 && sigma > smallest_substep * h && is_finite(es)) {
      sigma *= step_factor<Method::error_order>(es, false, ctl);
      return false;
    }
    if (!last) {
      tau += sigma;
      sigma = min_value(sigma * step_factor<Method::error_order>(es, true, ctl), h);
    }
    return true;
  }

  /// Puts the state part of `arg` on the cubic Hermite interpolant of the step from the
  /// problem's (t, y, f) to its end (y1, f1) at time tt.
  ODEATLAS_HD void place_on_step(double tt, const ProblemState<Model>& s, Vec<D>& arg) const {
    const double theta = (tt - s.t) / h, u = 1.0 - theta;
    ODEATLAS_UNROLL
    for (int i = 0; i < N; ++i) {
      const double dy = y1[i] - s.y[i], r3 = h * s.f[i] - dy, r4 = dy - h * f1[i] - r3;
      arg[i] = s.y[i] + theta * (dy + u * (r3 + theta * r4));
    }
  }

  /// A substep taken: w from its end v into the problem's y.
  ODEATLAS_HD static void take(const Vec<D>& v, Vec<D>& y) {
    ODEATLAS_UNROLL
    for (int i = 0; i < N; ++i) y[N + i] = v[N + i];
  }
  /// The step's end, from the problem's y (w at the end, L, which the step left as it was).
  ODEATLAS_HD Vec<D> end_state(const Vec<D>& y) const {
    Vec<D> out = y;
    ODEATLAS_UNROLL
    for (int i = 0; i < N; ++i) out[i] = y1[i];
    return out;
  }
  /// The step's end derivative from g, the right-hand side at end_state: the step's own for the
  /// state part (the one evaluated with the step, as the plain run has it).
  ODEATLAS_HD Vec<D> end_derivative(const Vec<D>& g) const {
    Vec<D> out = g;
    ODEATLAS_UNROLL
    for (int i = 0; i < N; ++i) out[i] = f1[i];
    return out;
  }
  /// The step's end time, as the step loop set it: its target, or t + h.
  ODEATLAS_HD double end_time(const Protocol& p, double t, long long samples) const {
    return clipped ? (sample_target ? p.section_time(samples + 1) : p.t_end) : t + h;
  }
};

/// What a plain model's step loop carries instead of a TangentPass: nothing.
struct NoTangentPass {
  static constexpr bool active = false;
};

template <class Model>
using TangentPassOf = std::conditional_t<is_tangent<Model>::value, TangentPass<Model>, NoTangentPass>;

/// The right-hand side of the step loop's attempts and of its one evaluation after them: the
/// model's own, or, during the problem's TangentPass (`along`), w's along the step being passed
/// over: the state part of the argument on the step's interpolant and its derivative zero, so
/// that only w (and L) move. One evaluation of the model either way, which a warp's lanes share.
/// A plain model's is the model's, unchanged.
template <class Model>
struct LoopRhs {
  const Model& m;
  const ProblemState<Model>& s;
  const TangentPassOf<Model>& pass;
  bool along;
  ODEATLAS_HD void rhs(double t, const Vec<Model::dimension>& v, Vec<Model::dimension>& dv) const {
    if constexpr (is_tangent<Model>::value) {
      Vec<Model::dimension> arg = v;
      if (along) pass.place_on_step(t, s, arg);
      m.rhs(t, arg, dv);
      if (along) {
        ODEATLAS_UNROLL
        for (int i = 0; i < Model::inner_dimension; ++i) dv[i] = 0.0;
      }
    } else {
      m.rhs(t, v, dv);
    }
  }
};

}  // namespace odeatlas

// The variational equation of a model, as a model: y' = f(y), w' = J(y) w (J w by dual numbers),
// plus the accumulated logarithm of the growth of w, renormalised at the end of any accepted step
// where |w|^2 has left [1e-8, 1e8]. Its largest Lyapunov exponent is the slope of log|w| + L over
// time.
#pragma once

#include <math.h>

#include "kernels/batch_view.hpp"
#include "kernels/dual.hpp"
#include "kernels/model_traits.hpp"
#include "kernels/problem_state.hpp"
#include "kernels/settings.hpp"
#include "kernels/status.hpp"
#include "kernels/vec.hpp"

namespace odeatlas {

template <class Model>
struct Tangent {
  static_assert(event_count_v<Model> == 0, "Lyapunov exponents of models with events need saltation matrices");
  static constexpr int inner_dimension = Model::dimension;
  static constexpr int dimension = 2 * inner_dimension + 1;  ///< y, w, L
  static constexpr const char* name = Model::name;
  static constexpr const auto& parameters = Model::parameters;
  static constexpr bool is_tangent = true;

  Model inner;

  static constexpr int coefficient_count = coefficient_count_v<Model>;
  static void coefficients(const double* p, double* c) { host_coefficients<Model>(p, c); }
  ODEATLAS_HD explicit Tangent(const double* c) : inner(c) {}

  ODEATLAS_HD void rhs(double t, const Vec<dimension>& y, Vec<dimension>& dy) const {
    constexpr int N = inner_dimension;
    Vec<N, Dual> yd, fd;
    ODEATLAS_UNROLL
    for (int i = 0; i < N; ++i) yd[i] = Dual(y[i], y[N + i]);
    inner.rhs(t, yd, fd);
    ODEATLAS_UNROLL
    for (int i = 0; i < N; ++i) {
      dy[i] = fd[i].v;
      dy[N + i] = fd[i].d;
    }
    dy[2 * N] = 0.0;
  }

  ODEATLAS_HD static double norm2(const Vec<dimension>& y) {
    double s = 0;
    ODEATLAS_UNROLL
    for (int i = 0; i < inner_dimension; ++i) s += y[inner_dimension + i] * y[inner_dimension + i];
    return s;
  }
  /// log |w| + L: grows like the largest Lyapunov exponent times t.
  ODEATLAS_HD static double log_growth(const Vec<dimension>& y) { return 0.5 * log(norm2(y)) + y[2 * inner_dimension]; }

  /// After an accepted step (kernels/model_traits.hpp): w' = J w is linear in w, so w and its
  /// derivative scale together and L takes the logarithm of the factor: log|w| + L and the
  /// direction of w are those of the unscaled run. Only where |w|^2 has left [1e-8, 1e8] (a
  /// norm and two comparisons a step; the rescaling itself is rare).
  ODEATLAS_HD void normalize(Vec<dimension>& y, Vec<dimension>& f) const {
    const double n2 = norm2(y);
    if (n2 <= 1e8 && n2 >= 1e-8) return;
    const double n = sqrt(n2);
    ODEATLAS_UNROLL
    for (int i = 0; i < inner_dimension; ++i) {
      y[inner_dimension + i] /= n;
      f[inner_dimension + i] /= n;
    }
    y[2 * inner_dimension] += log(n);
  }
};

template <class M, class = void>
struct is_tangent : std::false_type {};
template <class M>
struct is_tangent<M, std::void_t<decltype(M::is_tangent)>> : std::true_type {};

/// The components of the system itself (a variational run adds w and L after them).
template <class M>
constexpr int system_dimension() {
  if constexpr (is_tangent<M>::value) return M::inner_dimension;
  else return M::dimension;
}

/// The largest Lyapunov exponent over the recorded part: the slope of log_growth from the first
/// recorded section sample (or the start, without sections) to the end.
template <class Model>
struct LyapunovObserver {
  double t_start = 0, log_start = 0, exponent = NAN;
  bool started = false;
  ODEATLAS_HD void on_step(double, const Vec<Model::dimension>&, const Vec<Model::dimension>&, bool) {}
  ODEATLAS_HD void on_event(int, double, const Vec<Model::dimension>&) {}
  ODEATLAS_HD void on_sample(int index, double t, const Vec<Model::dimension>& y) {
    if constexpr (is_tangent<Model>::value) {
      if (index == 0) {
        t_start = t;
        log_start = Model::log_growth(y);
        started = true;
      }
    }
  }
  ODEATLAS_HD void on_end(Status, double t, const Vec<Model::dimension>& y) {
    if constexpr (is_tangent<Model>::value)
      if (started && t > t_start) exponent = (Model::log_growth(y) - log_start) / (t - t_start);
  }
  /// Without sections, from the start (w is a unit vector, L = 0).
  ODEATLAS_HD void start(const BatchView&, long long, const Protocol& p) {
    t_start = p.t0;
    started = !(p.section_period > 0);
  }
  template <class M>
  ODEATLAS_HD void store(const BatchView& v, long long i, const ProblemState<M>&, const Protocol&) const {
    if (double* out = v.get<Output::lyapunov>()) out[i] = exponent;
  }
};

}  // namespace odeatlas

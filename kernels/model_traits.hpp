// What the core needs to know about a model type, with defaults for the optional parts.
#pragma once

#include <math.h>

#include <type_traits>
#include <utility>

#include "kernels/hd.hpp"
#include "kernels/vec.hpp"

namespace odeatlas {

enum class Direction : int { rising = 1, falling = -1, both = 0 };

/// One named, documented parameter of a model (the order of a model's table is the order of
/// the values its constructor receives).
struct ParameterSpec {
  const char* name;
  double default_value;
  const char* unit;
  const char* description;
  /// Physically meaningful values lie between these bounds (a job or --set outside them is an
  /// error naming the parameter); an exclusive bound itself is not allowed.
  double lower = -HUGE_VAL;
  double upper = HUGE_VAL;
  bool lower_exclusive = false;
  bool upper_exclusive = false;
};

/// Whether `value` lies within the bounds of `p` (a ParameterSpec, or a type with the same four
/// bound fields).
template <class Bounds>
constexpr bool within_bounds(const Bounds& p, double value) {
  return (p.lower_exclusive ? value > p.lower : value >= p.lower) && (p.upper_exclusive ? value < p.upper : value <= p.upper);
}

/// One event surface g(t, y) = 0 of a model, with the crossing direction that triggers it.
struct EventSpec {
  const char* name;
  Direction direction;
  const char* description;
  /// false: a pure detection, whose affect leaves the state as it is (a Poincare plane, a
  /// turning point). A job that neither stops at nor records such an event does not look for it
  /// (solver setting watch_all_events; watched_events in src/backends/batch_setup.hpp).
  bool changes_state = true;
  /// true: g is affine in (t, y) (a coordinate's level, a plane), so that the dip test alone
  /// sees every double crossing of the step's cubic Hermite interpolant and the default takes
  /// no event probes (solver setting event_probes; docs/solver.md).
  bool affine = false;
};

namespace detail {
template <class M, class = void>
struct event_count : std::integral_constant<int, 0> {};
template <class M>
struct event_count<M, std::void_t<decltype(M::events)>>
    : std::integral_constant<int, int(sizeof(M::events) / sizeof(M::events[0]))> {};
}  // namespace detail

/// Number of events a model declares through its `static constexpr EventSpec events[]`.
template <class M>
constexpr int event_count_v = detail::event_count<M>::value;

template <class M>
constexpr int parameter_count_v = int(sizeof(M::parameters) / sizeof(M::parameters[0]));

/// Models whose equations run on coefficients derived from the physical parameters (the
/// Keller-Miksis C0..C12) declare `static constexpr int coefficient_count` and a host function
/// `static void coefficients(const double* parameters, double* c)`; their constructor takes the
/// coefficients, which the backends compute once per problem on the host. Other models' kernel
/// values are their parameters.
namespace detail {
template <class M, class = void>
struct coefficient_count : std::integral_constant<int, parameter_count_v<M>> {};
template <class M>
struct coefficient_count<M, std::void_t<decltype(M::coefficient_count)>> : std::integral_constant<int, M::coefficient_count> {};
template <class M, class = void>
struct has_coefficients : std::false_type {};
template <class M>
struct has_coefficients<M, std::void_t<decltype(M::coefficients(nullptr, nullptr))>> : std::true_type {};
}  // namespace detail

/// How many values a model's constructor takes.
template <class M>
constexpr int coefficient_count_v = detail::coefficient_count<M>::value;

/// Whether the model computes its constructor's values from its parameters (else it takes the
/// parameters as they are).
template <class M>
constexpr bool has_host_coefficients_v = detail::has_coefficients<M>::value;

/// The constructor's values for one problem from its physical parameters (host only).
template <class M>
void host_coefficients(const double* parameters, double* c) {
  static_assert(detail::has_coefficients<M>::value || coefficient_count_v<M> == parameter_count_v<M>,
                "a model with coefficient_count needs static void coefficients(const double*, double*)");
  if constexpr (detail::has_coefficients<M>::value) {
    M::coefficients(parameters, c);
  } else {
    for (int k = 0; k < parameter_count_v<M>; ++k) c[k] = parameters[k];
  }
}

/// The model for one problem from its physical parameters (host only).
template <class M>
M make_model(const double* parameters) {
  double c[coefficient_count_v<M>];
  host_coefficients<M>(parameters, c);
  return M(c);
}

/// A model may declare `void normalize(Vec<dimension>& y, Vec<dimension>& f) const`: called after
/// every accepted step with the new state and its derivative, it may move both along an exact
/// symmetry of the equations (no right-hand side is evaluated again). The variational run
/// rescales its tangent vector so: no event surface, no located landing, for what any step end
/// does exactly.
namespace detail {
template <class M, class = void>
struct has_normalize : std::false_type {};
template <class M>
struct has_normalize<M, std::void_t<decltype(std::declval<const M&>().normalize(std::declval<Vec<M::dimension>&>(),
                                                                               std::declval<Vec<M::dimension>&>()))>>
    : std::true_type {};
}  // namespace detail

template <class M>
constexpr bool has_step_normalization_v = detail::has_normalize<M>::value;

namespace detail {
template <class M, class = void>
struct declines_variational : std::false_type {};
template <class M>
struct declines_variational<M, std::void_t<decltype(M::variational_equation)>>
    : std::integral_constant<bool, !M::variational_equation> {};
}  // namespace detail

/// Whether the model has a variational equation (Lyapunov exponents): every model without events
/// whose right-hand side is a template over the number type (it is evaluated on dual numbers),
/// unless it declares `static constexpr bool variational_equation = false` (a right-hand side
/// that does not compile on dual numbers, or that nobody needs the exponent of).
template <class M>
constexpr bool has_variational_equation_v = event_count_v<M> == 0 && !detail::declines_variational<M>::value;

/// Applies the model's normalize (has_step_normalization_v) to an accepted step's end; nothing
/// for other models.
template <class M, int N>
ODEATLAS_HD void normalize_step_end(const M& m, Vec<N>& y, Vec<N>& f) {
  if constexpr (has_step_normalization_v<M>) m.normalize(y, f);
}

/// The models' event directions as a plain table, built at compile time so that device code
/// can index it (EventSpec tables themselves hold host strings).
template <class M>
ODEATLAS_HD constexpr FixedArray<int, event_count_v<M>> event_directions() {
  FixedArray<int, event_count_v<M>> table{};
  for (int e = 0; e < event_count_v<M>; ++e) table[e] = int(M::events[e].direction);
  return table;
}

}  // namespace odeatlas

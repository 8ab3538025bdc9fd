// A model type's metadata as the host sees it (ModelInfo), from its static tables: what each
// model's generated unit puts in its entry (src/backends/model_entry.hpp).
#pragma once

#include <type_traits>

#include "kernels/model_traits.hpp"
#include "src/model_catalog.hpp"

namespace odeatlas {
namespace detail {

template <class M, class = void>
struct has_invalid : std::false_type {};
template <class M>
struct has_invalid<M, std::void_t<decltype(&M::invalid)>> : std::true_type {};
template <class M, class = void>
struct has_states : std::false_type {};
template <class M>
struct has_states<M, std::void_t<decltype(M::states)>> : std::true_type {};
template <class M, class = void>
struct has_second_period : std::false_type {};
template <class M>
struct has_second_period<M, std::void_t<decltype(&M::second_period)>> : std::true_type {};

}  // namespace detail

template <class M>
ModelInfo describe() {
  ModelInfo info;
  info.name = M::name;
  info.description = M::description;
  info.dimension = M::dimension;
  if constexpr (detail::has_states<M>::value) {
    static_assert(sizeof(M::states) / sizeof(M::states[0]) == M::dimension, "a model's states name each component once");
    for (const char* s : M::states) info.states.push_back(s);
  }
  for (const ParameterSpec& p : M::parameters) info.parameters.push_back(p);
  if constexpr (event_count_v<M> > 0)
    for (const EventSpec& e : M::events) info.events.push_back(e);
  if constexpr (detail::has_invalid<M>::value) info.invalid = &M::invalid;
  if constexpr (detail::has_second_period<M>::value) info.second_period = &M::second_period;
  info.variational = has_variational_equation_v<M>;
  if constexpr (event_count_v<M> > 0) info.no_variational_reason = "a model with events";
  else if constexpr (!has_variational_equation_v<M>) info.no_variational_reason = "the model says its right-hand side has none";
  return info;
}

}  // namespace odeatlas

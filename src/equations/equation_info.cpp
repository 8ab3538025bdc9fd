// Describing a model given as equations (see equation_info.hpp).
#include "src/equations/equation_info.hpp"

#include <deque>
#include <mutex>

namespace odeatlas::equations {

namespace {

/// A description and the model it points into.
struct Described {
  EquationModel model;
  ModelInfo info;
};

}  // namespace

const ModelInfo& describe_equations(const EquationModel& m) {
  static std::deque<Described> kept;
  static std::mutex guard;
  const std::lock_guard<std::mutex> lock(guard);
  Described& d = kept.emplace_back(Described{m, {}});
  ModelInfo& info = d.info;
  info.name = d.model.name;
  info.description = d.model.description;
  info.dimension = static_cast<int>(d.model.states.size());
  info.states = d.model.states;
  for (const EquationParameter& p : d.model.parameters)
    info.parameters.push_back({p.name.c_str(), p.default_value, p.unit.c_str(), p.description.c_str(), p.lower, p.upper,
                               p.lower_exclusive, p.upper_exclusive});
  const Scope scope = scope_of(d.model);
  for (const EquationEvent& e : d.model.events)  // as model_header.cpp declares them to the kernels
    info.events.push_back({e.name.c_str(), e.direction, e.description.c_str(), !e.affect.empty(),
                           affine_in_time_and_states(e.surface, d.model, scope)});
  info.variational = d.model.events.empty();
  if (!info.variational) info.no_variational_reason = "a model with events";
  return info;
}

}  // namespace odeatlas::equations

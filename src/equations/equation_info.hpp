// What the host needs to know of a model given as equations (its names, parameters, events),
// before it is compiled: a job is checked against it, and only a job with no mistakes compiles.
#pragma once

#include "src/equations/equation_model.hpp"
#include "src/model_catalog.hpp"

namespace odeatlas::equations {

/// The model's description, kept for the life of the process (ModelInfo's tables point into it).
const ModelInfo& describe_equations(const EquationModel& m);

}  // namespace odeatlas::equations

// The named solver constants (step control and event handling) that a job or `--solver`
// may set, in one table so that every front end accepts the same names.
#pragma once

#include <string>
#include <vector>

#include "src/backends/backend.hpp"

namespace odeatlas {

struct SolverKey {
  const char* name;
  const char* description;
};

/// Every settable key, with what it means.
const std::vector<SolverKey>& solver_keys();

/// Sets `key` to `value` in `options`; InputError naming the key for unknown keys and for
/// values out of range (negative steps, a safety factor outside (0, 1], ...).
void set_solver_key(SolverOptions& options, const std::string& key, double value);

/// Checks the options as a whole (tolerances, ordering of limits); InputError otherwise.
void validate_solver_options(const SolverOptions& options, int dimension);

}  // namespace odeatlas

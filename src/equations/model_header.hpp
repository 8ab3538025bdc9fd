// Writes a model given as equations as a model header (docs/models.md, "The model contract"):
// the text odeatlas compiles, as a model file's, and `odeatlas models --job JOB --source` prints.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "src/equations/equation_model.hpp"

namespace odeatlas::equations {

/// Parameters compiled in as constants (`specialize = true`), per parameter: its value, or
/// nothing for one the scan varies. Empty: none.
struct Specialization {
  std::vector<std::optional<double>> fixed;
  bool any() const;
};

/// The header's text. Parameters an expression reads only through intermediates that read no
/// state and no t become per-problem coefficients, computed once on the host. With a
/// specialisation, constants are folded (0 * x is 0, x * 1 is x, x + 0 is x).
std::string model_header(const EquationModel& m, const Specialization& s = {});

/// The C++ type the header defines (VanDerPol for van_der_pol).
std::string model_type_name(const std::string& model_name);

}  // namespace odeatlas::equations

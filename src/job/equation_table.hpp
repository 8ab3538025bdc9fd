// A job's [model] table: a model given as equations (docs/models.md, "Equations in a job file"),
// read and checked before anything compiles.
#pragma once

#include "src/equations/equation_model.hpp"
#include "src/job/toml_reader.hpp"

namespace odeatlas {

/// The model of a [model] table. Every problem (a syntax error, an unknown name or function, a
/// wrong arity, a name given twice, an affect that assigns a non-state, a right-hand side
/// missing or given for a non-state, a name of a built-in model) is an InputError naming the
/// job file, line, column (for an expression) and key.
equations::EquationModel read_equation_table(const Reader& r, const toml::table& t);

}  // namespace odeatlas

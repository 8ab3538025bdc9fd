// The functions and constants of the equation language: what the parser accepts, with their
// arities (kernels/equation_math.hpp implements them for the generated models).
#pragma once

#include <string>

namespace odeatlas::equations {

struct MathFunction {
  const char* name;
  int arity;  ///< the number of arguments; -2: two or more (min, max)
  /// The value on doubles, for folding constants (a specialised model, docs/models.md).
  double (*evaluate)(const double* arguments, int count);
};

/// The function of that name; nullptr when there is none.
const MathFunction* find_math_function(const std::string& name);

/// Every function's name, for messages ("sin, cos, ...").
std::string math_function_names();

/// The names an expression may use besides the model's own: t (time) and pi.
bool is_builtin_name(const std::string& name);

}  // namespace odeatlas::equations

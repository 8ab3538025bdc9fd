// Expressions of the equation language (docs/models.md, "Equations in a job file"): the
// grammar, a Pratt parser over it, and the tree it builds.
//
//   expression := term (('+' | '-') term)*
//   term       := unary (('*' | '/') unary)*
//   unary      := ('-' | '+') unary | power
//   power      := primary (('^' | '**') unary)?        right-associative: 2^3^2 = 2^9
//   primary    := number | name | name '(' expression (',' expression)* ')' | '(' expression ')'
//   number     := digits ['.' digits] [('e' | 'E') ['+' | '-'] digits]  (or '.' digits ...)
//   name       := letter (letter | digit | '_')*        (letter: a-z, A-Z, '_')
//
// -x^2 is -(x^2), as in mathematics. Function names and arities are checked here
// (src/equations/math_functions.hpp); other names are the model's business (equation_model).
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace odeatlas::equations {

struct Expression {
  enum class Kind { number, name, negate, add, subtract, multiply, divide, power, call };
  Kind kind = Kind::number;
  double value = 0;          ///< a number's value
  std::string name;          ///< a name, or the function a call calls
  std::vector<Expression> operands;
  std::size_t offset = 0;    ///< where it starts in its text, from 0
};

/// What is wrong and where (offset into the text, from 0).
class SyntaxError : public std::runtime_error {
 public:
  SyntaxError(std::size_t offset, const std::string& what) : std::runtime_error(what), offset_(offset) {}
  std::size_t offset() const { return offset_; }

 private:
  std::size_t offset_;
};

/// The whole text as one expression; SyntaxError otherwise.
Expression parse_expression(const std::string& text);

/// `name = expression` (an event's affect); SyntaxError otherwise.
struct Assignment {
  std::string target;
  std::size_t target_offset = 0;
  Expression value;
};
Assignment parse_assignment(const std::string& text);

/// Calls f(name, offset) for every name the expression reads (function names excluded), in order.
template <class F>
void for_each_name(const Expression& e, F&& f) {
  if (e.kind == Expression::Kind::name) f(e.name, e.offset);
  for (const Expression& o : e.operands) for_each_name(o, f);
}

}  // namespace odeatlas::equations

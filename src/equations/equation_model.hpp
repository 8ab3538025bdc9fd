// A model given as equations (a job's [model] table, docs/models.md "Equations in a job file"),
// checked: every name an expression reads is a state, a parameter, an intermediate, t or pi,
// and the intermediates are in an order where each reads only those before it.
#pragma once

#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "kernels/model_traits.hpp"
#include "src/equations/expression.hpp"

namespace odeatlas::equations {

struct EquationParameter {
  std::string name;
  double default_value = 0;
  std::string unit = "1";
  std::string description;
  double lower = -HUGE_VAL, upper = HUGE_VAL;
  bool lower_exclusive = false, upper_exclusive = false;
};

struct NamedExpression {
  std::string name;
  Expression value;
};

struct EquationEvent {
  std::string name;
  std::string description;
  Direction direction = Direction::both;
  Expression surface;
  /// Assignments to states, all read from the state before the event (simultaneous).
  std::vector<NamedExpression> affect;
};

struct EquationModel {
  std::string name;
  std::string description;
  std::vector<std::string> states;
  std::vector<EquationParameter> parameters;
  /// In an order where each reads only states, parameters, t, pi and those before it.
  std::vector<NamedExpression> intermediates;
  std::vector<Expression> rhs;  ///< one per state, in the states' order
  std::vector<EquationEvent> events;
};

/// What a name in an expression stands for.
struct Meaning {
  enum class Kind { state, parameter, intermediate, time, pi };
  Kind kind;
  int index = 0;
};

/// The names of a model: states, parameters and intermediates (given so far), t and pi.
class Scope {
 public:
  /// Nothing when the name is free; else what it already is, for a message ("the parameter r").
  std::optional<std::string> taken(const std::string& name) const;
  void add(const std::string& name, Meaning m) { names_[name] = m; }
  /// nullptr when the name means nothing.
  const Meaning* find(const std::string& name) const;
  std::string known() const;  ///< for messages

 private:
  std::map<std::string, Meaning> names_;
};

/// The model's names (states, parameters, intermediates).
Scope scope_of(const EquationModel& m);

/// Orders `intermediates` so that each reads only those before it; ties stay alphabetical. A
/// cycle is an InputError naming its members.
std::vector<NamedExpression> dependency_order(std::vector<NamedExpression> intermediates);

/// Which inputs an expression reads, through the intermediates it uses.
struct Reads {
  bool state = false, time = false;
  std::vector<bool> parameters;     ///< per parameter
  std::vector<bool> intermediates;  ///< per intermediate
};
Reads reads_of(const Expression& e, const EquationModel& m, const Scope& s);

/// Whether the expression is affine in t and the states (through its intermediates): sums,
/// differences and negations of such, products with and quotients by factors that read neither.
/// An event surface that is lets the default take no event probe (EventSpec::affine).
bool affine_in_time_and_states(const Expression& e, const EquationModel& m, const Scope& s);

}  // namespace odeatlas::equations

// Names and dependencies of a model given as equations (see equation_model.hpp).
#include "src/equations/equation_model.hpp"

#include <set>

#include "src/equations/math_functions.hpp"
#include "src/util/errors.hpp"

namespace odeatlas::equations {

std::optional<std::string> Scope::taken(const std::string& name) const {
  if (name == "t") return std::string("the time t");
  if (name == "pi") return std::string("the constant pi");
  if (find_math_function(name)) return "the function " + name;
  const Meaning* m = find(name);
  if (!m) return std::nullopt;
  switch (m->kind) {
    case Meaning::Kind::state: return "the state " + name;
    case Meaning::Kind::parameter: return "the parameter " + name;
    default: return "the intermediate " + name;
  }
}

const Meaning* Scope::find(const std::string& name) const {
  static const Meaning time{Meaning::Kind::time, 0}, pi{Meaning::Kind::pi, 0};
  if (name == "t") return &time;
  if (name == "pi") return &pi;
  const auto it = names_.find(name);
  return it == names_.end() ? nullptr : &it->second;
}

std::string Scope::known() const {
  std::string states, parameters, intermediates;
  for (const auto& [name, m] : names_) {
    std::string& list = m.kind == Meaning::Kind::state ? states : m.kind == Meaning::Kind::parameter ? parameters : intermediates;
    list += (list.empty() ? "" : ", ") + name;
  }
  std::string out = "states " + (states.empty() ? "none" : states);
  out += "; parameters " + (parameters.empty() ? "none" : parameters);
  if (!intermediates.empty()) out += "; intermediates " + intermediates;
  return out + "; t, pi";
}

Scope scope_of(const EquationModel& m) {
  Scope s;
  for (std::size_t i = 0; i < m.states.size(); ++i) s.add(m.states[i], {Meaning::Kind::state, int(i)});
  for (std::size_t i = 0; i < m.parameters.size(); ++i) s.add(m.parameters[i].name, {Meaning::Kind::parameter, int(i)});
  for (std::size_t i = 0; i < m.intermediates.size(); ++i) s.add(m.intermediates[i].name, {Meaning::Kind::intermediate, int(i)});
  return s;
}

std::vector<NamedExpression> dependency_order(std::vector<NamedExpression> pending) {
  std::set<std::string> names;
  for (const NamedExpression& n : pending) names.insert(n.name);
  std::vector<NamedExpression> ordered;
  std::set<std::string> placed;
  while (!pending.empty()) {
    bool progress = false;
    for (std::size_t i = 0; i < pending.size();) {
      bool ready = true;
      for_each_name(pending[i].value, [&](const std::string& n, std::size_t) {
        if (names.count(n) && !placed.count(n)) ready = false;
      });
      if (ready) {
        placed.insert(pending[i].name);
        ordered.push_back(std::move(pending[i]));
        pending.erase(pending.begin() + static_cast<std::ptrdiff_t>(i));
        progress = true;
      } else {
        ++i;
      }
    }
    if (!progress) {
      std::string cycle;
      for (const NamedExpression& n : pending) cycle += (cycle.empty() ? "" : ", ") + n.name;
      throw InputError("the intermediates " + cycle + " depend on each other in a circle");
    }
  }
  return ordered;
}

Reads reads_of(const Expression& e, const EquationModel& m, const Scope& s) {
  Reads r;
  r.parameters.assign(m.parameters.size(), false);
  r.intermediates.assign(m.intermediates.size(), false);
  std::vector<const Expression*> todo{&e};
  while (!todo.empty()) {
    const Expression* x = todo.back();
    todo.pop_back();
    for_each_name(*x, [&](const std::string& n, std::size_t) {
      const Meaning* meaning = s.find(n);
      if (!meaning) return;
      switch (meaning->kind) {
        case Meaning::Kind::state: r.state = true; break;
        case Meaning::Kind::time: r.time = true; break;
        case Meaning::Kind::parameter: r.parameters[std::size_t(meaning->index)] = true; break;
        case Meaning::Kind::intermediate:
          if (!r.intermediates[std::size_t(meaning->index)]) {
            r.intermediates[std::size_t(meaning->index)] = true;
            todo.push_back(&m.intermediates[std::size_t(meaning->index)].value);
          }
          break;
        case Meaning::Kind::pi: break;
      }
    });
  }
  return r;
}

bool affine_in_time_and_states(const Expression& e, const EquationModel& m, const Scope& s) {
  const auto varies = [&](const Expression& x) {
    const Reads r = reads_of(x, m, s);
    return r.state || r.time;
  };
  const auto affine = [&](const Expression& x) { return affine_in_time_and_states(x, m, s); };
  if (!varies(e)) return true;
  using K = Expression::Kind;
  switch (e.kind) {
    case K::name: {
      const Meaning* meaning = s.find(e.name);
      return !(meaning && meaning->kind == Meaning::Kind::intermediate) ||
             affine(m.intermediates[static_cast<std::size_t>(meaning->index)].value);
    }
    case K::negate: return affine(e.operands[0]);
    case K::add:
    case K::subtract: return affine(e.operands[0]) && affine(e.operands[1]);
    case K::multiply:
      return (!varies(e.operands[0]) && affine(e.operands[1])) || (!varies(e.operands[1]) && affine(e.operands[0]));
    case K::divide: return !varies(e.operands[1]) && affine(e.operands[0]);
    default: return false;  // a power or a function of what varies
  }
}

}  // namespace odeatlas::equations

// Reading a job's [model] table (see equation_table.hpp).
#include "src/job/equation_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "src/equations/math_functions.hpp"
#include "src/model_catalog.hpp"

namespace odeatlas {

namespace {

using namespace equations;

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

/// A name the model declares: an identifier, not t, pi or a function, not declared before.
void check_new_name(const Reader& r, const toml::node& n, const std::string& key, const std::string& name, const Scope& scope) {
  if (!is_identifier(name))
    r.fail(n, key, "'" + name + "' is not a name (a letter or '_', then letters, digits or '_')");
  if (const std::optional<std::string> taken = scope.taken(name)) r.fail(n, key, "'" + name + "' is already " + *taken);
}

Expression expression(const Reader& r, const toml::node& n, const std::string& key) {
  const std::string text = r.string(n, key);
  try {
    return parse_expression(text);
  } catch (const SyntaxError& e) {
    r.fail_in_string(n, key, e.offset(), e.what());
  }
}

/// Every name the expression reads means something in the scope.
void check_names(const Reader& r, const toml::node& n, const std::string& key, const Expression& e, const Scope& scope) {
  for_each_name(e, [&](const std::string& name, std::size_t offset) {
    if (!scope.find(name)) r.fail_in_string(n, key, offset, "unknown name '" + name + "' (" + scope.known() + ")");
  });
}

/// A range bound from TOML: a number, or inf / -inf.
double bound(const Reader& r, const toml::node& n, const std::string& key) {
  if (n.is_floating_point() && std::isinf(n.as_floating_point()->get())) return n.as_floating_point()->get();
  return r.number(n, key);
}

/// `range = [low, high]` (both allowed) or `range = "(0, inf)"` (interval notation: ( and ) leave
/// the bound out).
void read_range(const Reader& r, const toml::node& n, const std::string& key, EquationParameter& p) {
  if (n.is_array()) {
    const toml::array& a = *n.as_array();
    if (a.size() != 2) r.fail(n, key, "expected [low, high] or an interval such as \"(0, inf)\"");
    p.lower = bound(r, a[0], key + "[0]");
    p.upper = bound(r, a[1], key + "[1]");
  } else if (n.is_string()) {
    const std::string s = n.as_string()->get();
    auto trim = [](std::string x) {
      x.erase(0, x.find_first_not_of(" \t"));
      x.erase(x.find_last_not_of(" \t") + 1);
      return x;
    };
    const std::string all = trim(s);
    const std::size_t comma = all.find(',');
    if (comma == std::string::npos || all.size() < 2 || (all.front() != '(' && all.front() != '[') ||
        (all.back() != ')' && all.back() != ']'))
      r.fail(n, key, "'" + s + "' is not an interval such as \"[0, 1]\", \"(0, inf)\" or \"(-inf, 2]\"");
    const std::string a = trim(all.substr(1, comma - 1)), b = trim(all.substr(comma + 1, all.size() - comma - 2));
    auto value = [&](const std::string& x) {
      if (x == "inf" || x == "+inf") return HUGE_VAL;
      if (x == "-inf") return -HUGE_VAL;
      char* end = nullptr;
      const double v = std::strtod(x.c_str(), &end);
      if (x.empty() || *end != '\0' || !std::isfinite(v)) r.fail(n, key, "'" + x + "' is not a number or inf");
      return v;
    };
    p.lower = value(a);
    p.upper = value(b);
    p.lower_exclusive = all.front() == '(' && std::isfinite(p.lower);
    p.upper_exclusive = all.back() == ')' && std::isfinite(p.upper);
  } else {
    r.fail(n, key, "expected [low, high] or an interval such as \"(0, inf)\"");
  }
  if (!(p.lower < p.upper)) r.fail(n, key, "the low bound must be below the high one");
}

EquationParameter read_parameter(const Reader& r, const std::string& name, const toml::node& n, const std::string& key) {
  EquationParameter p;
  p.name = name;
  if (!n.is_table()) {
    p.default_value = r.number(n, key);
    return p;
  }
  const toml::table& t = *n.as_table();
  r.only(t, key + ".", {"default", "unit", "description", "range"});
  const toml::node* d = t.get("default");
  if (!d) r.fail(n, key + ".default", "is required (the value a job that does not set it uses)");
  p.default_value = r.number(*d, key + ".default");
  if (auto* u = t.get("unit")) p.unit = r.string(*u, key + ".unit");
  if (auto* s = t.get("description")) p.description = r.string(*s, key + ".description");
  if (auto* g = t.get("range")) {
    read_range(r, *g, key + ".range", p);
    if (!within_bounds(p, p.default_value)) r.fail(*d, key + ".default", fmt::format("{:g} is outside its range", p.default_value));
  }
  return p;
}

Direction direction(const Reader& r, const toml::node& n, const std::string& key) {
  const std::string d = r.string(n, key);
  if (d == "rising") return Direction::rising;
  if (d == "falling") return Direction::falling;
  if (d == "both") return Direction::both;
  r.fail(n, key, "'" + d + "' is not a direction (rising, falling or both)");
}

EquationEvent read_event(const Reader& r, const toml::table& t, const std::string& key, std::size_t index,
                         const std::set<std::string>& earlier, const EquationModel& m, const Scope& scope) {
  r.only(t, key + ".", {"name", "surface", "direction", "affect", "description"});
  EquationEvent e;
  e.name = "event" + std::to_string(index + 1);
  if (auto* n = t.get("name")) {
    e.name = r.string(*n, key + ".name");
    if (!is_identifier(e.name)) r.fail(*n, key + ".name", "'" + e.name + "' is not a name");
    if (earlier.count(e.name)) r.fail(*n, key + ".name", "another event is already named '" + e.name + "'");
  }
  const toml::node* s = t.get("surface");
  if (!s) r.fail(t, key + ".surface", "is required: the expression whose zero crossing is the event (e.g. \"x\")");
  e.surface = expression(r, *s, key + ".surface");
  check_names(r, *s, key + ".surface", e.surface, scope);
  if (auto* d = t.get("direction")) e.direction = direction(r, *d, key + ".direction");
  std::string affect_text;
  if (auto* a = t.get("affect")) {
    std::vector<const toml::node*> items;
    if (a->is_array())
      for (const toml::node& item : *a->as_array()) items.push_back(&item);
    else
      items.push_back(a);
    std::set<std::string> assigned;
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string ik = key + ".affect" + (a->is_array() ? "[" + std::to_string(i) + "]" : "");
      const std::string text = r.string(*items[i], ik);
      Assignment as;
      try {
        as = parse_assignment(text);
      } catch (const SyntaxError& err) {
        r.fail_in_string(*items[i], ik, err.offset(), err.what());
      }
      const Meaning* target = scope.find(as.target);
      if (!target || target->kind != Meaning::Kind::state) {
        std::string states;
        for (const std::string& st : m.states) states += (states.empty() ? "" : ", ") + st;
        r.fail_in_string(*items[i], ik, as.target_offset,
                         "assigns '" + as.target + "', which is not a state (an affect changes states: " + states + ")");
      }
      if (!assigned.insert(as.target).second)
        r.fail_in_string(*items[i], ik, as.target_offset, "assigns '" + as.target + "' a second time in this event");
      check_names(r, *items[i], ik, as.value, scope);
      affect_text += (affect_text.empty() ? "" : "; ") + text;
      e.affect.push_back({as.target, std::move(as.value)});
    }
  }
  if (auto* n = t.get("description")) e.description = r.string(*n, key + ".description");
  else e.description = r.string(*s, key + ".surface") + " = 0" + (affect_text.empty() ? "" : "; affect " + affect_text);
  return e;
}

}  // namespace

EquationModel read_equation_table(const Reader& r, const toml::table& t) {
  r.only(t, "model.", {"name", "description", "states", "parameters", "intermediates", "rhs", "events"});
  EquationModel m;
  const toml::node* name = t.get("name");
  if (!name) r.fail(t, "model.name", "is required: the model's name (letters, digits, '_')");
  m.name = r.string(*name, "model.name");
  if (!is_identifier(m.name)) r.fail(*name, "model.name", "'" + m.name + "' is not a name (a letter or '_', then letters, digits or '_')");
  for (const ModelInfo& built_in : model_catalog())
    if (built_in.name == m.name)
      r.fail(*name, "model.name", "'" + m.name + "' is the name of a built-in model; a [model] needs a name of its own");
  if (auto* d = t.get("description")) m.description = r.string(*d, "model.description");

  Scope scope;
  const toml::node* states = t.get("states");
  if (!states) r.fail(t, "model.states", "is required: the state's components, in order (e.g. [\"x\", \"v\"])");
  const toml::array& sa = r.array(*states, "model.states");
  if (sa.empty()) r.fail(*states, "model.states", "is empty");
  for (std::size_t i = 0; i < sa.size(); ++i) {
    const std::string key = "model.states[" + std::to_string(i) + "]";
    const std::string s = r.string(sa[i], key);
    check_new_name(r, sa[i], key, s, scope);
    // y1..yN are the components' names everywhere in a job: a state may take one only in its place.
    if (s.size() > 1 && s[0] == 'y' && std::all_of(s.begin() + 1, s.end(), ::isdigit) && s != "y" + std::to_string(i + 1))
      r.fail(sa[i], key, "'" + s + "' would be component y" + std::to_string(i + 1) + " (y1..yN name the components in order)");
    scope.add(s, {Meaning::Kind::state, int(i)});
    m.states.push_back(s);
  }

  if (auto* p = t.get("parameters")) {
    for (const auto& [k, v] : r.table(*p, "model.parameters")) {
      const std::string pname(k.str()), key = "model.parameters." + pname;
      check_new_name(r, v, key, pname, scope);
      scope.add(pname, {Meaning::Kind::parameter, int(m.parameters.size())});
      m.parameters.push_back(read_parameter(r, pname, v, key));
    }
  }

  std::vector<NamedExpression> intermediates;
  std::map<std::string, const toml::node*> intermediate_nodes;
  if (auto* in = t.get("intermediates")) {
    for (const auto& [k, v] : r.table(*in, "model.intermediates")) {
      const std::string iname(k.str()), key = "model.intermediates." + iname;
      check_new_name(r, v, key, iname, scope);
      intermediates.push_back({iname, expression(r, v, key)});
      intermediate_nodes[iname] = &v;
    }
  }
  {
    Scope all = scope;
    for (const NamedExpression& n : intermediates) all.add(n.name, {Meaning::Kind::intermediate, 0});
    for (const NamedExpression& n : intermediates)
      check_names(r, *intermediate_nodes[n.name], "model.intermediates." + n.name, n.value, all);
  }
  const toml::node& intermediates_node = t.get("intermediates") ? *t.get("intermediates") : static_cast<const toml::node&>(t);
  m.intermediates = r.located(intermediates_node, "model.intermediates", [&] { return dependency_order(std::move(intermediates)); });
  scope = scope_of(m);

  const toml::node* rhs = t.get("rhs");
  if (!rhs) r.fail(t, "model.rhs", "is required: one expression per state, the state's derivative (e.g. x = \"v\")");
  const toml::table& rt = r.table(*rhs, "model.rhs");
  for (const auto& [k, v] : rt) {
    const Meaning* s = scope.find(std::string(k.str()));
    if (!s || s->kind != Meaning::Kind::state)
      r.fail(v, "model.rhs." + std::string(k.str()), "'" + std::string(k.str()) + "' is not a state (" + scope.known() + ")");
  }
  for (const std::string& s : m.states) {
    const toml::node* n = rt.get(s);
    if (!n) r.fail(*rhs, "model.rhs." + s, "is missing: every state needs its derivative");
    m.rhs.push_back(expression(r, *n, "model.rhs." + s));
    check_names(r, *n, "model.rhs." + s, m.rhs.back(), scope);
  }

  if (auto* ev = t.get("events")) {
    const toml::array& ea = r.array(*ev, "model.events");
    std::set<std::string> names;
    for (std::size_t i = 0; i < ea.size(); ++i) {
      const std::string key = "model.events[" + std::to_string(i) + "]";
      m.events.push_back(read_event(r, r.table(ea[i], key), key, i, names, m, scope));
      names.insert(m.events.back().name);
    }
  }
  return m;
}

}  // namespace odeatlas

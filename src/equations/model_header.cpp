// Writing a model header from equations (see model_header.hpp).
#include "src/equations/model_header.hpp"

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <map>
#include <sstream>

#include "src/equations/math_functions.hpp"

namespace odeatlas::equations {

namespace {

using Kind = Expression::Kind;

/// A double as C++ reads it back exactly ("1.0", "2.5e-07", "(-3.0)").
std::string literal(double v) {
  std::string s = fmt::format("{:.17g}", v);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return v < 0 ? "(" + s + ")" : s;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

Expression number(double v, std::size_t offset) {
  Expression e;
  e.kind = Kind::number;
  e.value = v;
  e.offset = offset;
  return e;
}

bool is_number(const Expression& e, double v) { return e.kind == Kind::number && e.value == v; }

/// The expression with the names `constant` knows replaced by their values, operations on
/// numbers alone carried out (finite results only), and 0 * x = 0, x * 1 = x, x / 1 = x,
/// x + 0 = x, x - 0 = x, 0 + x = x, x^1 = x.
Expression folded(const Expression& e, const std::function<std::optional<double>(const std::string&)>& constant) {
  if (e.kind == Kind::name) {
    if (const std::optional<double> v = constant(e.name)) return number(*v, e.offset);
    return e;
  }
  Expression out = e;
  bool all_numbers = true;
  for (Expression& o : out.operands) {
    o = folded(o, constant);
    all_numbers = all_numbers && o.kind == Kind::number;
  }
  if (e.kind == Kind::number) return out;
  if (all_numbers) {
    std::vector<double> x;
    for (const Expression& o : out.operands) x.push_back(o.value);
    double v = NAN;
    switch (e.kind) {
      case Kind::negate: v = -x[0]; break;
      case Kind::add: v = x[0] + x[1]; break;
      case Kind::subtract: v = x[0] - x[1]; break;
      case Kind::multiply: v = x[0] * x[1]; break;
      case Kind::divide: v = x[0] / x[1]; break;
      case Kind::power: v = std::pow(x[0], x[1]); break;
      case Kind::call: v = find_math_function(e.name)->evaluate(x.data(), int(x.size())); break;
      default: break;
    }
    if (std::isfinite(v)) return number(v, e.offset);
    return out;
  }
  const std::vector<Expression>& o = out.operands;
  switch (e.kind) {
    case Kind::multiply:
      if (is_number(o[0], 0) || is_number(o[1], 0)) return number(0, e.offset);
      if (is_number(o[1], 1)) return o[0];
      if (is_number(o[0], 1)) return o[1];
      break;
    case Kind::divide:
      if (is_number(o[1], 1)) return o[0];
      break;
    case Kind::add:
      if (is_number(o[1], 0)) return o[0];
      if (is_number(o[0], 0)) return o[1];
      break;
    case Kind::subtract:
      if (is_number(o[1], 0)) return o[0];
      break;
    case Kind::power:
      if (is_number(o[1], 1)) return o[0];
      break;
    default: break;
  }
  return out;
}

/// How names are written, and (optionally) calls: a call's text, or nothing for the usual one.
using Spell = std::function<std::string(const std::string&)>;
using CallHook = std::function<std::optional<std::string>(const Expression&)>;

/// C++ for the expression, fully parenthesised (the tree's order of operations, as written).
std::string cxx(const Expression& e, const Spell& spell, const CallHook& call = nullptr) {
  auto sub = [&](const Expression& o) { return cxx(o, spell, call); };
  auto op = [&](const char* symbol) { return "(" + sub(e.operands[0]) + " " + symbol + " " + sub(e.operands[1]) + ")"; };
  switch (e.kind) {
    case Kind::number: return literal(e.value);
    case Kind::name: return spell(e.name);
    case Kind::negate: return "(-" + sub(e.operands[0]) + ")";
    case Kind::add: return op("+");
    case Kind::subtract: return op("-");
    case Kind::multiply: return op("*");
    case Kind::divide: return op("/");
    case Kind::power: {
      const Expression& p = e.operands[1];
      if (p.kind == Kind::number && p.value == std::floor(p.value) && std::fabs(p.value) <= 16)
        return fmt::format("eqn::ipow<{}>({})", static_cast<int>(p.value), sub(e.operands[0]));
      return "eqn::pow(" + sub(e.operands[0]) + ", " + sub(p) + ")";
    }
    case Kind::call: {
      if (call)
        if (std::optional<std::string> shared = call(e)) return *shared;
      std::string s = sub(e.operands[0]);
      if (e.operands.size() == 1) return "eqn::" + e.name + "(" + s + ")";
      for (std::size_t i = 1; i < e.operands.size(); ++i) s = "eqn::" + e.name + "(" + s + ", " + sub(e.operands[i]) + ")";
      return s;
    }
  }
  return "";
}

/// The partner computed with a function in one call: sin with cos (sincos), sinpi with cospi.
const char* partner(const std::string& f) {
  if (f == "sin") return "cos";
  if (f == "cos") return "sin";
  if (f == "sinpi") return "cospi";
  if (f == "cospi") return "sinpi";
  return nullptr;
}

/// How the model's parts are written: which intermediates are per-problem coefficients (read
/// no state and no t), which are constants, and the expressions after folding.
class Writer {
 public:
  Writer(const EquationModel& m, const Specialization& s) : m_(m), scope_(scope_of(m)), special_(s.any()) {
    const std::size_t n = m.intermediates.size();
    hoisted_.assign(n, false);
    constant_.assign(n, std::nullopt);
    values_.resize(n);
    fixed_ = s.fixed;
    fixed_.resize(m.parameters.size());
    for (std::size_t k = 0; k < n; ++k) {
      const Reads r = reads_of(m.intermediates[k].value, m, scope_);
      hoisted_[k] = !r.state && !r.time;
      values_[k] = prepared(m.intermediates[k].value);
      if (special_ && values_[k].kind == Kind::number) constant_[k] = values_[k].value;
    }
  }

  /// The expression as the header computes it (folded when specialised).
  Expression prepared(const Expression& e) const {
    if (!special_) return e;
    return folded(e, [&](const std::string& name) -> std::optional<double> {
      const Meaning* meaning = scope_.find(name);
      if (meaning->kind == Meaning::Kind::pi) return M_PI;
      if (meaning->kind == Meaning::Kind::parameter) return fixed_[std::size_t(meaning->index)];
      if (meaning->kind == Meaning::Kind::intermediate) return constant_[std::size_t(meaning->index)];
      return std::nullopt;
    });
  }

  /// In device code: states y[i], parameters p_NAME, coefficients c_NAME, locals v_NAME.
  std::string device_name(const std::string& name) const {
    const Meaning& meaning = *scope_.find(name);
    switch (meaning.kind) {
      case Meaning::Kind::state: return fmt::format("y[{}]", meaning.index);
      case Meaning::Kind::parameter: return "p_" + name;
      case Meaning::Kind::intermediate: return (hoisted_[std::size_t(meaning.index)] ? "c_" : "v_") + name;
      case Meaning::Kind::time: return "t";
      case Meaning::Kind::pi: return literal(M_PI);
    }
    return name;
  }


  /// The local intermediates (not coefficients) the expressions need, in order.
  std::vector<std::size_t> needed_locals(const std::vector<const Expression*>& uses) const {
    std::vector<bool> needed(m_.intermediates.size(), false);
    for (const Expression* e : uses) {
      const Reads r = reads_of(prepared(*e), m_, scope_);
      for (std::size_t k = 0; k < needed.size(); ++k) needed[k] = needed[k] || r.intermediates[k];
    }
    std::vector<std::size_t> out;
    for (std::size_t k = 0; k < needed.size(); ++k)
      if (needed[k] && !hoisted_[k]) out.push_back(k);
    return out;
  }

  /// Whether the expression (prepared) reads the state, so is a dual number in a variational run.
  bool reads_state(const Expression& e) const { return reads_of(e, m_, scope_).state; }

  std::string name_text(const Expression& e) const {
    return cxx(e, [&](const std::string& n) { return device_name(n); });
  }

  /// The coefficients beyond the parameters: the hoisted intermediates, not constants, that
  /// the device code reads itself (the others are steps on the way, computed on the host alone).
  std::vector<std::size_t> coefficients() const {
    std::vector<bool> read(hoisted_.size(), false);
    auto mark = [&](const Expression& e) {
      for_each_name(prepared(e), [&](const std::string& n, std::size_t) {
        const Meaning& meaning = *scope_.find(n);
        if (meaning.kind == Meaning::Kind::intermediate) read[std::size_t(meaning.index)] = true;
      });
    };
    for (const Expression& e : m_.rhs) mark(e);
    for (const EquationEvent& e : m_.events) {
      mark(e.surface);
      for (const NamedExpression& a : e.affect) mark(a.value);
    }
    for (std::size_t k = 0; k < hoisted_.size(); ++k)
      if (!hoisted_[k]) mark(m_.intermediates[k].value);
    std::vector<std::size_t> out;
    for (std::size_t k = 0; k < hoisted_.size(); ++k)
      if (hoisted_[k] && !constant_[k] && read[k]) out.push_back(k);
    return out;
  }

  /// Every hoisted intermediate that is not a constant, in order (the host computes them all).
  std::vector<std::size_t> host_steps() const {
    std::vector<std::size_t> out;
    for (std::size_t k = 0; k < hoisted_.size(); ++k)
      if (hoisted_[k] && !constant_[k]) out.push_back(k);
    return out;
  }

  std::string host(const Expression& e) const {
    return cxx(prepared(e), [&](const std::string& name) {
      const Meaning& meaning = *scope_.find(name);
      if (meaning.kind == Meaning::Kind::parameter) return fmt::format("p[{}]", meaning.index);
      if (meaning.kind == Meaning::Kind::intermediate) return "c_" + name;
      return device_name(name);
    });
  }

  const Expression& value(std::size_t k) const { return values_[k]; }
  const std::string& intermediate_name(std::size_t k) const { return m_.intermediates[k].name; }
  bool special() const { return special_; }
  bool fixed(std::size_t p) const { return special_ && fixed_[p].has_value(); }
  const Scope& scope() const { return scope_; }

 private:
  const EquationModel& m_;
  Scope scope_;
  bool special_;
  std::vector<std::optional<double>> fixed_;
  std::vector<bool> hoisted_;
  std::vector<std::optional<double>> constant_;
  std::vector<Expression> values_;
};

/// One function body (the right-hand side, an event's surface, an affect): its local
/// intermediates and results, with each call that occurs more than once computed once, and sin
/// and cos (sinpi and cospi) of one argument on doubles computed together (sincos, sincos_pi).
class Body {
 public:
  Body(const Writer& w, std::vector<const Expression*> results, std::string indent) : w_(w), indent_(std::move(indent)) {
    for (const Expression* e : results) prepared_.push_back(w.prepared(*e));
    locals_ = w.needed_locals(results);
    for (const std::size_t k : locals_) count(w.value(k));
    for (const Expression& e : prepared_) count(e);
  }

  /// The locals' definitions.
  std::string locals() {
    std::string out;
    for (const std::size_t k : locals_) {
      const std::string text = emit(w_.value(k));
      out += take() + indent_ + "const auto v_" + w_.intermediate_name(k) + " = " + text + ";\n";
    }
    return out;
  }

  /// Result i's C++; the definitions it needs first go to `lines`.
  std::string result(std::size_t i, std::string& lines) {
    const std::string text = emit(prepared_[i]);
    lines += take();
    return text;
  }

 private:
  struct Call {
    std::string function, argument;  ///< the argument's text (one-argument functions)
    bool dual = false;
    int uses = 0;
    std::string local;  ///< its local's name once defined
  };

  void count(const Expression& e) {
    for (const Expression& o : e.operands) count(o);
    if (e.kind != Kind::call) return;
    Call& c = calls_[w_.name_text(e)];
    c.function = e.name;
    c.argument = e.operands.size() == 1 ? w_.name_text(e.operands[0]) : "";
    c.dual = w_.reads_state(e);
    ++c.uses;
  }

  const Call* partner_of(const Call& c) const {
    const char* p = partner(c.function);
    if (!p || c.dual) return nullptr;
    const auto it = calls_.find(std::string("eqn::") + p + "(" + c.argument + ")");
    return it == calls_.end() ? nullptr : &it->second;
  }

  std::string emit(const Expression& e) {
    return cxx(e, [&](const std::string& n) { return w_.device_name(n); },
               [&](const Expression& call) -> std::optional<std::string> {
                 const std::string key = w_.name_text(call);
                 Call& c = calls_.at(key);
                 const Call* p = partner_of(c);
                 if (c.uses < 2 && !p) return std::nullopt;
                 if (c.local.empty()) define(call, c, p);
                 return c.local;
               });
  }

  void define(const Expression& call, Call& c, const Call* p) {
    const std::string name = "f" + std::to_string(next_++);
    if (p) {
      // Both at once; the argument (its own shared calls defined first) is a double.
      const std::string argument = emit(call.operands[0]);
      const bool pi = c.function == "sinpi" || c.function == "cospi";
      const bool sine = c.function == "sin" || c.function == "sinpi";
      Call& other = calls_.at(std::string("eqn::") + partner(c.function) + "(" + c.argument + ")");
      c.local = name + (sine ? "s" : "c");
      other.local = name + (sine ? "c" : "s");
      lines_ += indent_ + "double " + name + "s, " + name + "c;\n" + indent_ + (pi ? "sincos_pi(" : "eqn::sincos(") + argument +
                ", " + name + "s, " + name + "c);\n";
      return;
    }
    std::string text = cxx(call, [&](const std::string& n) { return w_.device_name(n); },
                           [&](const Expression& inner) -> std::optional<std::string> {
                             if (&inner == &call) return std::nullopt;
                             return emit(inner);
                           });
    c.local = name;
    lines_ += indent_ + "const auto " + name + " = " + text + ";\n";
  }

  std::string take() {
    std::string out;
    out.swap(lines_);
    return out;
  }

  const Writer& w_;
  std::string indent_;
  std::vector<Expression> prepared_;
  std::vector<std::size_t> locals_;
  std::map<std::string, Call> calls_;
  std::string lines_;
  int next_ = 0;
};

std::string bound(double v) { return std::isinf(v) ? (v < 0 ? "-HUGE_VAL" : "HUGE_VAL") : literal(v); }

const char* direction_name(Direction d) {
  return d == Direction::rising ? "Direction::rising" : d == Direction::falling ? "Direction::falling" : "Direction::both";
}

}  // namespace

bool Specialization::any() const {
  for (const std::optional<double>& v : fixed)
    if (v) return true;
  return false;
}

std::string model_type_name(const std::string& model_name) {
  std::string out;
  bool upper = true;
  for (const char c : model_name) {
    if (c == '_') {
      upper = true;
      continue;
    }
    out += upper ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
    upper = false;
  }
  if (out.empty() || std::isdigit(static_cast<unsigned char>(out[0]))) out = "Model" + out;
  return out;
}

std::string model_header(const EquationModel& m, const Specialization& s) {
  const Writer w(m, s);
  const std::string type = model_type_name(m.name);
  const int n = static_cast<int>(m.states.size());
  const std::size_t np = m.parameters.size();
  std::ostringstream h;
  h << "// Written by odeatlas from a job's [model] table (docs/models.md, \"Equations in a job file\")"
    << (w.special() ? ",\n// specialised: the parameters the job fixes are constants.\n" : ".\n")
    << "#pragma once\n\n#include <math.h>\n\n"
    << "#include \"kernels/equation_math.hpp\"\n#include \"kernels/model_traits.hpp\"\n#include \"kernels/vec.hpp\"\n\n"
    << "namespace odeatlas::job_models {\n\n"
    << "struct " << type << " {\n"
    << "  static constexpr const char* name = " << quoted(m.name) << ";\n"
    << "  static constexpr const char* description = " << quoted(m.description) << ";\n"
    << "  static constexpr int dimension = " << n << ";\n"
    << "  static constexpr const char* states[] = {";
  for (int i = 0; i < n; ++i) h << (i ? ", " : "") << quoted(m.states[std::size_t(i)]);
  h << "};\n  static constexpr ParameterSpec parameters[] = {\n";
  for (const EquationParameter& p : m.parameters)
    h << "      {" << quoted(p.name) << ", " << literal(p.default_value) << ", " << quoted(p.unit) << ", " << quoted(p.description)
      << ", " << bound(p.lower) << ", " << bound(p.upper) << ", " << (p.lower_exclusive ? "true" : "false") << ", "
      << (p.upper_exclusive ? "true" : "false") << "},\n";
  h << "  };\n";
  if (!m.events.empty()) {
    h << "  static constexpr EventSpec events[] = {\n";
    for (const EquationEvent& e : m.events)  // as equation_info.cpp describes them to the host
      h << "      {" << quoted(e.name) << ", " << direction_name(e.direction) << ", " << quoted(e.description) << ", "
        << (e.affect.empty() ? "false" : "true") << ", "
        << (affine_in_time_and_states(e.surface, m, w.scope()) ? "true" : "false") << "},\n";
    h << "  };\n";
  }
  const std::vector<std::size_t> coefficients = w.coefficients();
  if (!coefficients.empty()) {
    h << "  // Intermediates that read only parameters: computed once per problem, on the host.\n"
      << "  static constexpr int coefficient_count = " << np + coefficients.size() << ";\n"
      << "  static void coefficients(const double* p, double* c) {\n"
      << "    for (int i = 0; i < " << np << "; ++i) c[i] = p[i];\n";
    for (const std::size_t k : w.host_steps())
      h << "    const double c_" << m.intermediates[k].name << " = " << w.host(w.value(k)) << ";\n";
    for (std::size_t j = 0; j < coefficients.size(); ++j)
      h << "    c[" << np + j << "] = c_" << m.intermediates[coefficients[j]].name << ";\n";
    h << "  }\n";
  }
  h << "\n";
  std::string members, init;
  for (std::size_t i = 0; i < np; ++i) {
    if (w.fixed(i)) continue;
    members += "  double p_" + m.parameters[i].name + ";\n";
    init += std::string(init.empty() ? " : " : ", ") + "p_" + m.parameters[i].name + "(c[" + std::to_string(i) + "])";
  }
  for (std::size_t j = 0; j < coefficients.size(); ++j) {
    const std::string& name = m.intermediates[coefficients[j]].name;
    members += "  double c_" + name + ";\n";
    init += std::string(init.empty() ? " : " : ", ") + "c_" + name + "(c[" + std::to_string(np + j) + "])";
  }
  h << members << "\n  ODEATLAS_HD explicit " << type << "(const double* c)" << init << " {" << (init.empty() ? " (void)c; " : "")
    << "}\n\n";

  std::vector<const Expression*> rhs;
  for (const Expression& e : m.rhs) rhs.push_back(&e);
  h << "  template <class S>  // double, or Dual for the variational equation\n"
    << "  ODEATLAS_HD void rhs([[maybe_unused]] double t, [[maybe_unused]] const Vec<" << n << ", S>& y, Vec<" << n
    << ", S>& dy) const {\n";
  {
    Body body(w, rhs, "    ");
    h << body.locals();
    for (int i = 0; i < n; ++i) {
      std::string lines;
      const std::string text = body.result(std::size_t(i), lines);
      h << lines << "    dy[" << i << "] = " << text << ";  // " << m.states[std::size_t(i)] << "'\n";
    }
  }
  h << "  }\n";

  if (!m.events.empty()) {
    h << "  ODEATLAS_HD double event([[maybe_unused]] int e, [[maybe_unused]] double t, [[maybe_unused]] const Vec<" << n
      << ">& y) const {\n";
    for (std::size_t k = 0; k < m.events.size(); ++k) {
      Body body(w, {&m.events[k].surface}, "      ");
      h << "    if (e == " << k << ") {  // " << m.events[k].name << "\n" << body.locals();
      std::string lines;
      const std::string text = body.result(0, lines);
      h << lines << "      return " << text << ";\n    }\n";
    }
    h << "    return 0;\n  }\n";
    h << "  ODEATLAS_HD void affect([[maybe_unused]] int e, [[maybe_unused]] double t, [[maybe_unused]] Vec<" << n
      << ">& y) const {\n";
    for (std::size_t k = 0; k < m.events.size(); ++k) {
      const EquationEvent& ev = m.events[k];
      if (ev.affect.empty()) continue;
      std::vector<const Expression*> uses;
      for (const NamedExpression& a : ev.affect) uses.push_back(&a.value);
      Body body(w, uses, "      ");
      h << "    if (e == " << k << ") {  // " << ev.name << ": every new value from the state before the event\n"
        << body.locals();
      for (std::size_t j = 0; j < ev.affect.size(); ++j) {
        std::string lines;
        const std::string text = body.result(j, lines);
        h << lines << "      const double new" << j << " = " << text << ";\n";
      }
      for (std::size_t j = 0; j < ev.affect.size(); ++j)
        h << "      y[" << w.scope().find(ev.affect[j].name)->index << "] = new" << j << ";  // " << ev.affect[j].name << "\n";
      h << "    }\n";
    }
    h << "  }\n";
  }
  h << "};\n\n}  // namespace odeatlas::job_models\n";
  return h.str();
}

}  // namespace odeatlas::equations

// The equation language (src/equations): the parser's grammar and messages, the functions'
// derivatives on dual numbers (kernels/equation_math.hpp) against finite differences, and the
// header writer's coefficients and specialisation.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>

#include "kernels/equation_math.hpp"
#include "src/equations/equation_model.hpp"
#include "src/equations/expression.hpp"
#include "src/equations/math_functions.hpp"
#include "src/equations/model_header.hpp"
#include "src/util/errors.hpp"

namespace odeatlas::equations {
namespace {

/// The expression's value, evaluated here independently of the writer.
double value(const Expression& e, const std::map<std::string, double>& names) {
  using K = Expression::Kind;
  std::vector<double> x;
  for (const Expression& o : e.operands) x.push_back(value(o, names));
  switch (e.kind) {
    case K::number: return e.value;
    case K::name: return names.at(e.name);
    case K::negate: return -x[0];
    case K::add: return x[0] + x[1];
    case K::subtract: return x[0] - x[1];
    case K::multiply: return x[0] * x[1];
    case K::divide: return x[0] / x[1];
    case K::power: return std::pow(x[0], x[1]);
    case K::call: return find_math_function(e.name)->evaluate(x.data(), int(x.size()));
  }
  return NAN;
}

double eval(const std::string& text, std::map<std::string, double> names = {}) { return value(parse_expression(text), names); }

TEST(EquationParser, PrecedenceAndAssociativity) {
  EXPECT_EQ(eval("1 + 2*3"), 7);
  EXPECT_EQ(eval("(1 + 2)*3"), 9);
  EXPECT_EQ(eval("10 - 4 - 3"), 3);      // left to right
  EXPECT_EQ(eval("64/4/2"), 8);
  EXPECT_EQ(eval("2^3^2"), 512);         // right to left
  EXPECT_EQ(eval("2**3"), 8);
  EXPECT_EQ(eval("-2^2"), -4);           // -(2^2), as in mathematics
  EXPECT_EQ(eval("2^-1"), 0.5);
  EXPECT_EQ(eval("-x*y", {{"x", 3}, {"y", 4}}), -12);
  EXPECT_EQ(eval("2*-3"), -6);
  EXPECT_EQ(eval("+4 - -1"), 5);
  EXPECT_EQ(eval("1.5e3 + .5 + 2E-1"), 1500.7);
  EXPECT_EQ(eval("max(1, 7, 3) + min(4, -2)"), 5);
  EXPECT_DOUBLE_EQ(eval("atan2(1, 1)*4"), M_PI);
  EXPECT_DOUBLE_EQ(eval("hypot(3, 4) + sign(-2) + abs(-1) + cbrt(27)"), 8);
  EXPECT_DOUBLE_EQ(eval("sinpi(0.5) + cospi(1)"), 0);
  // The tree says where each part starts.
  const Expression e = parse_expression("a + sin(b)");
  EXPECT_EQ(e.operands[1].offset, 4u);
  EXPECT_EQ(e.operands[1].operands[0].offset, 8u);
}

TEST(EquationParser, MistakesNameTheirPlace) {
  const std::pair<const char*, std::pair<std::size_t, const char*>> cases[] = {
      {"", {0, "empty"}},
      {"x +", {3, "ends too soon"}},
      {"(x + 1", {6, "expected ')'"}},
      {"x + 1)", {5, "without a matching"}},
      {"2x", {1, "right after a number"}},
      {"x y", {2, "expected an operator"}},
      {"x # 1", {2, "unexpected character"}},
      {"foo(1)", {0, "unknown function 'foo'"}},
      {"sin(1, 2)", {0, "sin takes 1 argument, given 2"}},
      {"pow(1)", {0, "pow takes 2 arguments"}},
      {"min(1)", {0, "two or more"}},
      {"cos + 1", {0, "is a function"}},
      {"1e", {1, "exponent has no digits"}},
      {"1e999", {0, "too large"}},
      {"sin(1 2)", {6, "expected an operator"}},
  };
  for (const auto& [text, expected] : cases) {
    try {
      parse_expression(text);
      ADD_FAILURE() << text;
    } catch (const SyntaxError& e) {
      EXPECT_EQ(e.offset(), expected.first) << text << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(expected.second), std::string::npos) << text << ": " << e.what();
    }
  }
  const Assignment a = parse_assignment(" v = -r*v");
  EXPECT_EQ(a.target, "v");
  EXPECT_EQ(a.target_offset, 1u);
  EXPECT_EQ(value(a.value, {{"r", 0.5}, {"v", 2}}), -1);
  EXPECT_THROW(parse_assignment("v -r*v"), SyntaxError);
  EXPECT_THROW(parse_assignment("2 = v"), SyntaxError);
}

/// Each function's derivative on duals against a central difference of its value on doubles.
TEST(EquationMath, DualDerivativesMatchFiniteDifferences) {
  using F = std::function<Dual(const Dual&)>;
  using G = std::function<double(double)>;
  const std::tuple<const char*, F, G, double> cases[] = {
      {"sin", [](const Dual& x) { return eqn::sin(x); }, [](double x) { return eqn::sin(x); }, 0.7},
      {"cos", [](const Dual& x) { return eqn::cos(x); }, [](double x) { return eqn::cos(x); }, 0.7},
      {"sinpi", [](const Dual& x) { return eqn::sinpi(x); }, [](double x) { return eqn::sinpi(x); }, 0.3},
      {"cospi", [](const Dual& x) { return eqn::cospi(x); }, [](double x) { return eqn::cospi(x); }, 0.3},
      {"tan", [](const Dual& x) { return eqn::tan(x); }, [](double x) { return eqn::tan(x); }, 0.4},
      {"asin", [](const Dual& x) { return eqn::asin(x); }, [](double x) { return eqn::asin(x); }, 0.4},
      {"acos", [](const Dual& x) { return eqn::acos(x); }, [](double x) { return eqn::acos(x); }, 0.4},
      {"atan", [](const Dual& x) { return eqn::atan(x); }, [](double x) { return eqn::atan(x); }, 1.4},
      {"sinh", [](const Dual& x) { return eqn::sinh(x); }, [](double x) { return eqn::sinh(x); }, 0.9},
      {"cosh", [](const Dual& x) { return eqn::cosh(x); }, [](double x) { return eqn::cosh(x); }, 0.9},
      {"tanh", [](const Dual& x) { return eqn::tanh(x); }, [](double x) { return eqn::tanh(x); }, 0.9},
      {"exp", [](const Dual& x) { return eqn::exp(x); }, [](double x) { return eqn::exp(x); }, 0.9},
      {"log", [](const Dual& x) { return eqn::log(x); }, [](double x) { return eqn::log(x); }, 2.5},
      {"log10", [](const Dual& x) { return eqn::log10(x); }, [](double x) { return eqn::log10(x); }, 2.5},
      {"sqrt", [](const Dual& x) { return eqn::sqrt(x); }, [](double x) { return eqn::sqrt(x); }, 2.5},
      {"cbrt", [](const Dual& x) { return eqn::cbrt(x); }, [](double x) { return eqn::cbrt(x); }, 2.5},
      {"abs", [](const Dual& x) { return eqn::abs(x); }, [](double x) { return eqn::abs(x); }, -1.5},
      {"ipow<3>", [](const Dual& x) { return eqn::ipow<3>(x); }, [](double x) { return eqn::ipow<3>(x); }, 1.3},
      {"ipow<-2>", [](const Dual& x) { return eqn::ipow<-2>(x); }, [](double x) { return eqn::ipow<-2>(x); }, 1.3},
      {"pow(x, 2.5)", [](const Dual& x) { return eqn::pow(x, 2.5); }, [](double x) { return eqn::pow(x, 2.5); }, 1.3},
      {"pow(2.5, x)", [](const Dual& x) { return eqn::pow(2.5, x); }, [](double x) { return eqn::pow(2.5, x); }, 1.3},
      {"pow(x, x)", [](const Dual& x) { return eqn::pow(x, x); }, [](double x) { return eqn::pow(x, x); }, 1.3},
      {"atan2(x, 2)", [](const Dual& x) { return eqn::atan2(x, 2.0); }, [](double x) { return eqn::atan2(x, 2.0); }, 0.6},
      {"atan2(1, x)", [](const Dual& x) { return eqn::atan2(1.0, x); }, [](double x) { return eqn::atan2(1.0, x); }, 0.6},
      {"hypot(x, 2)", [](const Dual& x) { return eqn::hypot(x, 2.0); }, [](double x) { return eqn::hypot(x, 2.0); }, 0.6},
      {"min(x, 1)", [](const Dual& x) { return eqn::min(x, 1.0); }, [](double x) { return eqn::min(x, 1.0); }, 0.6},
      {"max(x, 1)", [](const Dual& x) { return eqn::max(x, 1.0); }, [](double x) { return eqn::max(x, 1.0); }, 0.6},
      {"max(1, 2x)", [](const Dual& x) { return eqn::max(1.0, 2 * x); }, [](double x) { return eqn::max(1.0, 2 * x); }, 0.6},
  };
  for (const auto& [name, dual, plain, x] : cases) {
    const Dual d = dual(Dual(x, 1.0));
    EXPECT_EQ(d.v, plain(x)) << name;
    const double h = 1e-6, fd = (plain(x + h) - plain(x - h)) / (2 * h);
    EXPECT_NEAR(d.d, fd, 1e-7 * std::max(1.0, std::fabs(fd))) << name;
  }
  EXPECT_EQ(eqn::sign(Dual(-3.0, 1.0)).d, 0);
}

EquationModel oscillator() {
  EquationModel m;
  m.name = "osc";
  m.states = {"x", "v"};
  m.parameters = {{"k", 2.0}, {"f", 0.0}, {"w", 3.0}};
  m.intermediates = dependency_order({{"k4", parse_expression("k2*k2")}, {"k2", parse_expression("k*k")},
                                      {"force", parse_expression("f*sin(w*t)")}});
  m.rhs = {parse_expression("v"), parse_expression("-k4*x + force")};
  return m;
}

TEST(EquationHeader, IntermediatesInDependencyOrderCoefficientsOnTheHost) {
  const EquationModel m = oscillator();
  ASSERT_EQ(m.intermediates.size(), 3u);
  EXPECT_EQ(m.intermediates[0].name, "k2");
  EXPECT_EQ(m.intermediates[1].name, "force");
  EXPECT_EQ(m.intermediates[2].name, "k4");  // after k2, which it reads
  EXPECT_THROW(dependency_order({{"a", parse_expression("b")}, {"b", parse_expression("a + 1")}}), InputError);
  const std::string h = model_header(m);
  EXPECT_NE(h.find("struct Osc {"), std::string::npos);
  // k4 is read by the right-hand side: a coefficient; k2 only on the way to it: the host's alone.
  EXPECT_NE(h.find("static constexpr int coefficient_count = 4;"), std::string::npos) << h;
  EXPECT_NE(h.find("const double c_k2 = (p[0] * p[0]);"), std::string::npos) << h;
  EXPECT_NE(h.find("double c_k4;"), std::string::npos) << h;
  EXPECT_EQ(h.find("double c_k2;"), std::string::npos) << h;
  // force reads t: computed where it is used.
  EXPECT_NE(h.find("const auto v_force = (p_f * eqn::sin((p_w * t)));"), std::string::npos) << h;
}

TEST(EquationEvents, AffineSurfacesAreToldApart) {
  // Affine in (t, x, v): no default event probe is needed for them (EventSpec::affine).
  EquationModel m = oscillator();
  m.intermediates.push_back({"shift", parse_expression("k4 * x - t")});  // affine through an intermediate
  m.intermediates.push_back({"energy", parse_expression("v*v + k*x*x")});
  const Scope s = scope_of(m);
  for (const char* affine : {"x", "x - 0.5", "-(2*v + t)/k", "k4*x + sin(w)*v", "shift + 1", "x*k - v/(k+1)", "k*k"})
    EXPECT_TRUE(affine_in_time_and_states(parse_expression(affine), m, s)) << affine;
  for (const char* curved : {"x*v", "x^2", "sin(x)", "1/x", "energy", "force", "k/(x+1)", "t*t"})
    EXPECT_FALSE(affine_in_time_and_states(parse_expression(curved), m, s)) << curved;
  m.events.push_back({"level", "", Direction::falling, parse_expression("x - 0.5"), {}});
  m.events.push_back({"kick", "", Direction::rising, parse_expression("x*v"), {{"v", parse_expression("-v")}}});
  const std::string h = model_header(m);
  EXPECT_NE(h.find("{\"level\", Direction::falling, \"\", false, true},"), std::string::npos) << h;
  EXPECT_NE(h.find("{\"kick\", Direction::rising, \"\", true, false},"), std::string::npos) << h;
}

TEST(EquationHeader, SpecialisationFoldsTheFixedParameters) {
  const EquationModel m = oscillator();
  Specialization s;
  s.fixed = {2.0, 0.0, std::nullopt};  // k and f fixed, w on an axis
  const std::string h = model_header(m, s);
  // k4 = 16 is a constant; f = 0 removes the forcing (0 * x is 0, x + 0 is x).
  EXPECT_NE(h.find("dy[1] = ((-16.0) * y[0]);"), std::string::npos) << h;
  EXPECT_EQ(h.find("coefficient_count"), std::string::npos) << h;
  EXPECT_EQ(h.find("sin"), std::string::npos) << h;
  EXPECT_NE(h.find("double p_w;"), std::string::npos) << h;
  EXPECT_EQ(h.find("double p_k;"), std::string::npos) << h;
  EXPECT_EQ(model_type_name("van_der_pol"), "VanDerPol");
  EXPECT_EQ(model_type_name("2d"), "Model2d");
}

}  // namespace
}  // namespace odeatlas::equations

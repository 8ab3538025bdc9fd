// The equation language's function table (see math_functions.hpp).
#include "src/equations/math_functions.hpp"

#include <cmath>
#include <iterator>

namespace odeatlas::equations {

namespace {

template <double (*f)(double)>
double unary(const double* x, int) { return f(x[0]); }
template <double (*f)(double, double)>
double binary(const double* x, int) { return f(x[0], x[1]); }

double sinpi(double x) { return std::sin(M_PI * x); }
double cospi(double x) { return std::cos(M_PI * x); }
double sign(double x) { return double(x > 0) - double(x < 0); }
double smaller(const double* x, int n) {
  double m = x[0];
  for (int i = 1; i < n; ++i) m = x[i] < m ? x[i] : m;
  return m;
}
double larger(const double* x, int n) {
  double m = x[0];
  for (int i = 1; i < n; ++i) m = x[i] > m ? x[i] : m;
  return m;
}

const MathFunction functions[] = {
    {"sin", 1, unary<std::sin>},     {"cos", 1, unary<std::cos>},     {"sinpi", 1, unary<sinpi>},
    {"cospi", 1, unary<cospi>},     {"tan", 1, unary<std::tan>},
    {"asin", 1, unary<std::asin>},   {"acos", 1, unary<std::acos>},   {"atan", 1, unary<std::atan>},
    {"atan2", 2, binary<std::atan2>}, {"sinh", 1, unary<std::sinh>},  {"cosh", 1, unary<std::cosh>},
    {"tanh", 1, unary<std::tanh>},   {"exp", 1, unary<std::exp>},     {"log", 1, unary<std::log>},
    {"log10", 1, unary<std::log10>}, {"sqrt", 1, unary<std::sqrt>},   {"cbrt", 1, unary<std::cbrt>},
    {"abs", 1, unary<std::fabs>},    {"sign", 1, unary<sign>},        {"pow", 2, binary<std::pow>},
    {"hypot", 2, binary<std::hypot>}, {"min", -2, smaller},           {"max", -2, larger},
};

}  // namespace

const MathFunction* find_math_function(const std::string& name) {
  for (const MathFunction& f : functions)
    if (name == f.name) return &f;
  return nullptr;
}

std::string math_function_names() {
  std::string out;
  for (const MathFunction& f : functions) out += (out.empty() ? "" : ", ") + std::string(f.name);
  return out;
}

bool is_builtin_name(const std::string& name) { return name == "t" || name == "pi"; }

}  // namespace odeatlas::equations

// The functions of the equation language (docs/models.md, "Equations in a job file"), for the
// models odeatlas writes from a job's [model] table: each on doubles (the C library's) and on
// dual numbers (its derivative exact), so that one right-hand side serves the plain and the
// variational run. Two-argument functions take any mix of the two. The table of names and
// arities the parser checks is src/equations/math_functions.cpp; the two must list the same.
#pragma once

#include <math.h>

#include <type_traits>

#include "kernels/dual.hpp"
#include "kernels/fast_math.hpp"
#include "kernels/hd.hpp"

namespace odeatlas::eqn {

/// double when both are, else Dual.
template <class A, class B>
using Common = std::conditional_t<std::is_same_v<A, double> && std::is_same_v<B, double>, double, Dual>;

ODEATLAS_HD double value_of(double a) { return a; }
ODEATLAS_HD double value_of(const Dual& a) { return a.v; }
ODEATLAS_HD double slope_of(double) { return 0; }
ODEATLAS_HD double slope_of(const Dual& a) { return a.d; }

// One function on doubles is the C library's alone (no derivative computed and thrown away);
// on duals, sin, cos, exp, log and sqrt are kernels/dual.hpp's, as a built-in model's are.
ODEATLAS_HD double sin(double a) { return ::sin(a); }
ODEATLAS_HD Dual sin(const Dual& a) { return ad::sin(a); }
ODEATLAS_HD double cos(double a) { return ::cos(a); }
ODEATLAS_HD Dual cos(const Dual& a) { return ad::cos(a); }
ODEATLAS_HD double exp(double a) { return ::exp(a); }
ODEATLAS_HD Dual exp(const Dual& a) { return ad::exp(a); }
ODEATLAS_HD double log(double a) { return ::log(a); }
ODEATLAS_HD Dual log(const Dual& a) { return ad::log(a); }
ODEATLAS_HD double sqrt(double a) { return ::sqrt(a); }
ODEATLAS_HD Dual sqrt(const Dual& a) { return ad::sqrt(a); }
/// sin(pi a) and cos(pi a): exact at whole and half a, and on the GPU without the rounding of
/// pi a (the built-in models' forcing terms, kernels/fast_math.hpp).
using odeatlas::sincos_pi;
/// On duals both at once: d sin(pi a) = pi cos(pi a) da, d cos(pi a) = -pi sin(pi a) da.
ODEATLAS_HD void sincos_pi(const Dual& a, Dual& s, Dual& c) {
  double sv, cv;
  sincos_pi(a.v, sv, cv);
  s = {sv, M_PI * cv * a.d};
  c = {cv, -M_PI * sv * a.d};
}
template <class A>
ODEATLAS_HD A sinpi(const A& a) {
  A s, c;
  sincos_pi(a, s, c);
  return s;
}
template <class A>
ODEATLAS_HD A cospi(const A& a) {
  A s, c;
  sincos_pi(a, s, c);
  return c;
}
/// sin and cos of one argument at once (the same values as each alone).
ODEATLAS_HD void sincos(double a, double& s, double& c) { ::sincos(a, &s, &c); }
ODEATLAS_HD double tan(double a) { return ::tan(a); }
ODEATLAS_HD Dual tan(const Dual& a) {
  const double f = ::tan(a.v);
  return {f, (1 + f * f) * a.d};
}
ODEATLAS_HD double asin(double a) { return ::asin(a); }
ODEATLAS_HD Dual asin(const Dual& a) { return {::asin(a.v), a.d / ::sqrt(1 - a.v * a.v)}; }
ODEATLAS_HD double acos(double a) { return ::acos(a); }
ODEATLAS_HD Dual acos(const Dual& a) { return {::acos(a.v), -a.d / ::sqrt(1 - a.v * a.v)}; }
ODEATLAS_HD double atan(double a) { return ::atan(a); }
ODEATLAS_HD Dual atan(const Dual& a) { return {::atan(a.v), a.d / (1 + a.v * a.v)}; }
ODEATLAS_HD double sinh(double a) { return ::sinh(a); }
ODEATLAS_HD Dual sinh(const Dual& a) { return {::sinh(a.v), ::cosh(a.v) * a.d}; }
ODEATLAS_HD double cosh(double a) { return ::cosh(a); }
ODEATLAS_HD Dual cosh(const Dual& a) { return {::cosh(a.v), ::sinh(a.v) * a.d}; }
ODEATLAS_HD double tanh(double a) { return ::tanh(a); }
ODEATLAS_HD Dual tanh(const Dual& a) {
  const double f = ::tanh(a.v);
  return {f, (1 - f * f) * a.d};
}
ODEATLAS_HD double log10(double a) { return ::log10(a); }
ODEATLAS_HD Dual log10(const Dual& a) { return {::log10(a.v), a.d / (a.v * 2.302585092994045684)}; }
ODEATLAS_HD double cbrt(double a) { return ::cbrt(a); }
ODEATLAS_HD Dual cbrt(const Dual& a) {
  const double f = ::cbrt(a.v);
  return {f, a.d / (3 * f * f)};
}
ODEATLAS_HD double abs(double a) { return ::fabs(a); }
ODEATLAS_HD Dual abs(const Dual& a) { return a.v < 0 ? -a : a; }
/// -1, 0 or 1 (its derivative 0).
ODEATLAS_HD double sign(double a) { return double(a > 0) - double(a < 0); }
ODEATLAS_HD Dual sign(const Dual& a) { return {sign(a.v), 0.0}; }

/// a^n for a whole n, by multiplications from the left (x^3 is (x x) x), as a model's author
/// would write it by hand; n < 0 is 1 / a^-n.
template <int n, class S>
ODEATLAS_HD S ipow(const S& a) {
  if constexpr (n < 0) return 1.0 / ipow<-n>(a);
  else if constexpr (n == 0) return S(1.0);
  else if constexpr (n == 1) return a;
  else return ipow<n - 1>(a) * a;
}

ODEATLAS_HD Dual pow(const Dual& a, double p) { return ad::pow(a, p); }
template <class A, class B>
ODEATLAS_HD Common<A, B> pow(const A& a, const B& b) {
  const double x = value_of(a), p = value_of(b), f = ::pow(x, p);
  if constexpr (std::is_same_v<Common<A, B>, double>) {
    return f;
  } else {
    // d(x^p) = p x^(p-1) dx + x^p log(x) dp; the second term only where p varies.
    const double dp = slope_of(b);
    return {f, p * ::pow(x, p - 1) * slope_of(a) + (dp != 0 ? f * ::log(x) * dp : 0.0)};
  }
}
template <class A, class B>
ODEATLAS_HD Common<A, B> atan2(const A& a, const B& b) {
  const double y = value_of(a), x = value_of(b), f = ::atan2(y, x);
  if constexpr (std::is_same_v<Common<A, B>, double>) return f;
  else return {f, (x * slope_of(a) - y * slope_of(b)) / (x * x + y * y)};
}
template <class A, class B>
ODEATLAS_HD Common<A, B> hypot(const A& a, const B& b) {
  const double x = value_of(a), y = value_of(b), f = ::hypot(x, y);
  if constexpr (std::is_same_v<Common<A, B>, double>) return f;
  else return {f, (x * slope_of(a) + y * slope_of(b)) / f};
}
/// The smaller (larger) of the two, with its derivative; the first where they are equal.
template <class A, class B>
ODEATLAS_HD Common<A, B> min(const A& a, const B& b) {
  return value_of(b) < value_of(a) ? Common<A, B>(b) : Common<A, B>(a);
}
template <class A, class B>
ODEATLAS_HD Common<A, B> max(const A& a, const B& b) {
  return value_of(b) > value_of(a) ? Common<A, B>(b) : Common<A, B>(a);
}

}  // namespace odeatlas::eqn

// Forward-mode dual numbers v + d eps (eps^2 = 0): a model's right-hand side evaluated on them
// gives f(y) and the directional derivative J(y) w exactly, with no Jacobian written by hand.
#pragma once

#include <math.h>

#include "kernels/hd.hpp"

// A namespace of its own, so that the math overloads below are found only by argument-dependent
// lookup on Dual arguments and never hide ::sin, ::pow, ... for doubles in model code.
namespace odeatlas::ad {

struct Dual {
  double v = 0;  ///< value
  double d = 0;  ///< derivative along the chosen direction
  ODEATLAS_HD Dual() {}
  ODEATLAS_HD Dual(double value) : v(value) {}  // NOLINT: constants enter expressions as duals
  ODEATLAS_HD Dual(double value, double derivative) : v(value), d(derivative) {}
  ODEATLAS_HD Dual& operator+=(const Dual& b) { v += b.v; d += b.d; return *this; }
  ODEATLAS_HD Dual& operator-=(const Dual& b) { v -= b.v; d -= b.d; return *this; }
  ODEATLAS_HD Dual& operator*=(const Dual& b) { d = d * b.v + v * b.d; v *= b.v; return *this; }
};

ODEATLAS_HD Dual operator-(const Dual& a) { return {-a.v, -a.d}; }
ODEATLAS_HD Dual operator+(const Dual& a, const Dual& b) { return {a.v + b.v, a.d + b.d}; }
ODEATLAS_HD Dual operator-(const Dual& a, const Dual& b) { return {a.v - b.v, a.d - b.d}; }
ODEATLAS_HD Dual operator*(const Dual& a, const Dual& b) { return {a.v * b.v, a.d * b.v + a.v * b.d}; }
ODEATLAS_HD Dual operator/(const Dual& a, const Dual& b) { return {a.v / b.v, (a.d * b.v - a.v * b.d) / (b.v * b.v)}; }
ODEATLAS_HD Dual operator+(const Dual& a, double b) { return {a.v + b, a.d}; }
ODEATLAS_HD Dual operator+(double a, const Dual& b) { return {a + b.v, b.d}; }
ODEATLAS_HD Dual operator-(const Dual& a, double b) { return {a.v - b, a.d}; }
ODEATLAS_HD Dual operator-(double a, const Dual& b) { return {a - b.v, -b.d}; }
ODEATLAS_HD Dual operator*(const Dual& a, double b) { return {a.v * b, a.d * b}; }
ODEATLAS_HD Dual operator*(double a, const Dual& b) { return {a * b.v, a * b.d}; }
ODEATLAS_HD Dual operator/(const Dual& a, double b) { return {a.v / b, a.d / b}; }
ODEATLAS_HD Dual operator/(double a, const Dual& b) { return {a / b.v, -a * b.d / (b.v * b.v)}; }

ODEATLAS_HD Dual sin(const Dual& a) { return {::sin(a.v), ::cos(a.v) * a.d}; }
ODEATLAS_HD Dual cos(const Dual& a) { return {::cos(a.v), -::sin(a.v) * a.d}; }
ODEATLAS_HD Dual exp(const Dual& a) {
  const double e = ::exp(a.v);
  return {e, e * a.d};
}
ODEATLAS_HD Dual log(const Dual& a) { return {::log(a.v), a.d / a.v}; }
ODEATLAS_HD Dual sqrt(const Dual& a) {
  const double s = ::sqrt(a.v);
  return {s, a.d / (2 * s)};
}
ODEATLAS_HD Dual pow(const Dual& a, double p) {
  const double q = ::pow(a.v, p);
  return {q, p * q / a.v * a.d};
}

}  // namespace odeatlas::ad

namespace odeatlas {
using ad::Dual;
}  // namespace odeatlas

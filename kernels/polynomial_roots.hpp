// The largest root modulus of a small monic polynomial with real coefficients, on host and
// device: the Durand-Kerner (Weierstrass) iteration, all roots at once in complex arithmetic.
#pragma once

#include <math.h>

#include "kernels/hd.hpp"

namespace odeatlas {

struct Complex {
  double re = 0, im = 0;
};
ODEATLAS_HD Complex operator+(Complex a, Complex b) { return {a.re + b.re, a.im + b.im}; }
ODEATLAS_HD Complex operator-(Complex a, Complex b) { return {a.re - b.re, a.im - b.im}; }
ODEATLAS_HD Complex operator*(Complex a, Complex b) { return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re}; }
ODEATLAS_HD Complex operator/(Complex a, Complex b) {
  const double d = b.re * b.re + b.im * b.im;
  return {(a.re * b.re + a.im * b.im) / d, (a.im * b.re - a.re * b.im) / d};
}
ODEATLAS_HD double modulus(Complex a) { return hypot(a.re, a.im); }

/// max |z| over the roots of z^N + c[N-1] z^(N-1) + ... + c[0]; NaN when the iteration does not
/// converge (it does for any such polynomial in practice; multiple roots converge linearly).
template <int N>
ODEATLAS_HD double largest_root_modulus(const double (&c)[N]) {
  auto value = [&](Complex z) {
    Complex p{1.0, 0.0};
    for (int k = N - 1; k >= 0; --k) p = p * z + Complex{c[k], 0.0};
    return p;
  };
  double bound = 0;  // Cauchy: every root lies within 1 + max |c_k|
  for (int k = 0; k < N; ++k) bound = fabs(c[k]) > bound ? fabs(c[k]) : bound;
  const double radius = 1.0 + bound;
  Complex z[N];
  for (int k = 0; k < N; ++k) {  // spread on a circle, off the real axis (symmetric starts stall)
    const double angle = 6.283185307179586 * k / N + 0.4;
    z[k] = {0.5 * radius * cos(angle), 0.5 * radius * sin(angle)};
  }
  for (int iteration = 0; iteration < 500; ++iteration) {
    double change = 0;
    for (int k = 0; k < N; ++k) {
      Complex denominator{1.0, 0.0};
      for (int j = 0; j < N; ++j)
        if (j != k) denominator = denominator * (z[k] - z[j]);
      if (denominator.re == 0 && denominator.im == 0) denominator = {1e-300, 0.0};
      const Complex step = value(z[k]) / denominator;
      z[k] = z[k] - step;
      const double size = modulus(step);
      change = size > change ? size : change;
    }
    if (change <= 1e-15 * radius) {
      double largest = 0;
      for (int k = 0; k < N; ++k) largest = modulus(z[k]) > largest ? modulus(z[k]) : largest;
      return largest;
    }
  }
  return NAN;
}

}  // namespace odeatlas

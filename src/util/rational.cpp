// Exact periods of periodic forcing.
#include "src/util/rational.hpp"

#include <fmt/format.h>

#include <cmath>

#include "src/util/errors.hpp"

namespace odeatlas {

Rational exact_rational(double x, const char* what, long long max_den) {
  if (!(x > 0) || !std::isfinite(x)) throw InputError(fmt::format("{} = {:g} is not a positive finite ratio", what, x));
  // Convergents h/k of the continued fraction of x.
  long long h0 = 0, h1 = 1, k0 = 1, k1 = 0;
  double r = x;
  for (int i = 0; i < 64; ++i) {
    const double a = std::floor(r);
    if (a > 9e15) break;
    const long long ai = static_cast<long long>(a);
    const long long h2 = ai * h1 + h0, k2 = ai * k1 + k0;
    if (k2 > max_den) break;
    h0 = h1; h1 = h2; k0 = k1; k1 = k2;
    if (std::fabs(static_cast<double>(h1) / static_cast<double>(k1) - x) <= 1e-9 * x) return {h1, k1};
    const double frac = r - a;
    if (frac <= 0) break;
    r = 1 / frac;
  }
  throw InputError(fmt::format("{} = {:.17g} is not a rational p/q with q <= {} (the forcing would be quasi-periodic)",
                               what, x, max_den));
}

double global_period(double t2, const char* what) {
  const Rational q = exact_rational(t2, what);
  const double t = static_cast<double>(q.num);  // lcm(q/q, p/q) = lcm(q, p)/q = p for coprime p, q
  if (t > max_global_period)
    throw InputError(fmt::format("{} = {}/{} gives a global period of {} first-forcing periods, more than {}", what,
                                 q.num, q.den, q.num, max_global_period));
  return t;
}

}  // namespace odeatlas

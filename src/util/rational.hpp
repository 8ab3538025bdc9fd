// Exact periods of periodic forcing: frequency ratios recovered as small rationals, and the
// least common multiple of two periods (the global Poincaré section of dual-frequency driving).
#pragma once

namespace odeatlas {

struct Rational {
  long long num = 0, den = 1;
};

constexpr long long max_period_denominator = 1000;  ///< ratios p/q with q above this are not accepted
constexpr double max_global_period = 10000;          ///< in units of the first period

/// The rational p/q (q <= max_den, lowest terms) equal to x within 1e-9 relative (continued
/// fractions); InputError naming `what` when there is none.
Rational exact_rational(double x, const char* what, long long max_den = max_period_denominator);

/// lcm(1, t2) for a period t2 given in units of the first period: with t2 = p/q in lowest
/// terms it is p. InputError when t2 is not rational or the result exceeds max_global_period.
double global_period(double t2, const char* what);

}  // namespace odeatlas

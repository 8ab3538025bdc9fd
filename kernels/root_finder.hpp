// Bracketing root finder (Anderson-Bjorck false position with a bisection safeguard) for event
// times.
#pragma once

#include "kernels/hd.hpp"
#include "kernels/vec.hpp"

namespace odeatlas {

/// Finds a sign change of g on [a, b] (g(a) and g(b) of opposite signs, as given by ga, gb)
/// to a bracket width of at most `width`; returns the end of the final bracket that lies on
/// gb's side, so the returned point is always past the crossing. Converges superlinearly on
/// smooth g, also when the root lies within the tolerance of an end; a bisection step is forced
/// whenever the bracket has not halved in the three iterations before, so the number of
/// iterations is bounded by about 4 log2((b - a) / width).
template <class F>
ODEATLAS_HD double locate_sign_change(const F& g, double a, double b, double ga, double gb,
                                      double width, int max_iterations = 200) {
  int side = 0;  // which end moved last time: when the same one moves twice, the other end's value
                 // is scaled down (Anderson-Bjorck), so that end moves too
  double last_width = 0.0;  // the bracket's width at the last multiple of four iterations
  for (int it = 0; it < max_iterations && b - a > width; ++it) {
    double x = (a * gb - b * ga) / (gb - ga);
    const double w = b - a;
    if (it % 4 == 0) last_width = w;
    const bool stalled = (it % 4 == 3) && w > 0.5 * last_width;  // not halved in three iterations
    if (!(x >= a && x <= b) || stalled) x = 0.5 * (a + b);
    // No closer to an end than half the tolerance: a root the secant puts next to an end is
    // then bracketed by this evaluation. (A guard relative to the bracket, as before, turned
    // such a root into a bisection from the other end: some 30 evaluations an event.)
    x = min_value(max_value(x, a + 0.5 * width), b - 0.5 * width);
    if (!(x > a && x < b)) {  // on an end: the tolerance is below the ends' rounding
      x = 0.5 * (a + b);
      if (!(x > a && x < b)) break;  // no representable point left inside
    }
    const double gx = g(x);
    if ((gx < 0) == (gb < 0) && gx != 0.0) {
      if (side == -1) {
        const double m = 1.0 - gx / gb;
        ga *= m > 0.0 ? m : 0.5;
      }
      b = x;
      gb = gx;
      side = -1;
    } else {
      const double gn = (gx == 0.0) ? (gb < 0 ? 1e-300 : -1e-300) : gx;  // a zero stays on the near side
      if (side == 1) {
        const double m = 1.0 - gn / ga;
        gb *= m > 0.0 ? m : 0.5;
      }
      a = x;
      ga = gn;
      side = 1;
    }
  }
  return b;
}

}  // namespace odeatlas

// Bracketing root finder (Illinois false position with bisection safeguard) for event times.
#pragma once

#include "kernels/hd.hpp"
#include "kernels/vec.hpp"

namespace odeatlas {

/// Finds a sign change of g on [a, b] (g(a) and g(b) of opposite signs, as given by ga, gb)
/// to a bracket width of at most `width`; returns the end of the final bracket that lies on
/// gb's side, so the returned point is always past the crossing. Converges superlinearly on
/// smooth g; a bisection step is forced whenever the bracket fails to halve, so the number of
/// iterations is bounded by about 2 log2((b - a) / width).
template <class F>
ODEATLAS_HD double locate_sign_change(const F& g, double a, double b, double ga, double gb,
                                      double width, int max_iterations = 200) {
  int side = 0;  // which end was kept last time (Illinois halves the stale end's value)
  double last_width = b - a;
  for (int it = 0; it < max_iterations && b - a > width; ++it) {
    double x = (a * gb - b * ga) / (gb - ga);
    const double w = b - a;
    const bool stalled = (it % 3 == 2) && w > 0.5 * last_width;
    if (!(x > a + 1e-3 * w && x < b - 1e-3 * w) || stalled) x = 0.5 * (a + b);
    if (it % 3 == 2) last_width = w;
    if (!(x > a && x < b)) break;  // no representable point left inside
    const double gx = g(x);
    if ((gx < 0) == (gb < 0) && gx != 0.0) {
      b = x;
      gb = gx;
      if (side == -1) ga *= 0.5;
      side = -1;
    } else {
      a = x;
      ga = (gx == 0.0) ? (gb < 0 ? 1e-300 : -1e-300) : gx;  // a zero stays on the near side
      if (side == 1) gb *= 0.5;
      side = 1;
    }
  }
  return b;
}

}  // namespace odeatlas

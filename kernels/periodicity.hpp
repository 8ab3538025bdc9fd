// The period of an attractor from its last recorded section points.
#pragma once

#include "kernels/hd.hpp"
#include "kernels/vec.hpp"

namespace odeatlas {

/// The smallest p in 1..max_period for which the last recorded section points (a ring of
/// `capacity` slots holding `count` samples, laid out as SectionWriter writes them) repeat
/// with period p: |x_j - x_(j-p)| <= tol * max(1, |x_j|) for every component and every pair
/// in the window, which must hold at least 2p points. 0: none (chaos, quasi-periodicity, a
/// longer period, or too few points).
/// N: components per slot (the layout); Compared: how many of them (the first) must repeat.
template <int N, int Compared = N>
ODEATLAS_HD int detect_period(const double* samples, long long stride, long long problem, int capacity, int count,
                              int max_period, double tol) {
  const int points = count < capacity ? count : capacity;
  const int first = count - points;  // sample number of the oldest point kept
  for (int p = 1; p <= max_period && 2 * p <= points; ++p) {
    bool repeats = true;
    for (int j = first + p; j < count && repeats; ++j) {
      const long long a = j % capacity, b = (j - p) % capacity;
      ODEATLAS_UNROLL
      for (int i = 0; i < Compared; ++i) {
        const double x = samples[(a * N + i) * stride + problem], y = samples[(b * N + i) * stride + problem];
        if (!(abs_value(x - y) <= tol * max_value(1.0, abs_value(x)))) repeats = false;
      }
    }
    if (repeats) return p;
  }
  return 0;
}

}  // namespace odeatlas

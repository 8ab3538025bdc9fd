// The period of an attractor from its last recorded section points.
#pragma once

#include "kernels/hd.hpp"
#include "kernels/sample_ring.hpp"
#include "kernels/vec.hpp"

namespace odeatlas {

/// The smallest p in 1..max_period for which the last `count` samples of a ring (at most its
/// capacity of them) repeat with period p: |x_j - x_(j-p)| <= tol * max(1, |x_j|) for every
/// compared value and every pair in the window, which must hold at least 2p points. 0: none
/// (chaos, quasi-periodicity, a longer period, or too few points).
/// Compared: how many of the ring's values (the first) must repeat.
template <int Compared, int Slots>
ODEATLAS_HD int detect_period(const SampleRing<Slots>& ring, int count, int max_period, double tol) {
  const int points = count < ring.capacity ? count : ring.capacity;
  const int first = count - points;  // sample number of the oldest point kept
  for (int p = 1; p <= max_period && 2 * p <= points; ++p) {
    bool repeats = true;
    for (int j = first + p; j < count && repeats; ++j) {
      ODEATLAS_UNROLL
      for (int i = 0; i < Compared; ++i) {
        const double x = ring.at(j, i), y = ring.at(j - p, i);
        if (!(abs_value(x - y) <= tol * max_value(1.0, abs_value(x)))) repeats = false;
      }
    }
    if (repeats) return p;
  }
  return 0;
}

}  // namespace odeatlas

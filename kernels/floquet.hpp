// The largest Lyapunov exponent of a converged periodic orbit from the tangent vector at its
// section points. Once the orbit repeats with period p (section periods of length T), every p-th
// tangent vector follows w_(j+1) = Phi w_j with the orbit's monodromy matrix Phi (N x N), so by
// Cayley-Hamilton the sequence obeys Phi's characteristic recurrence
//   w_(j+N) + c_(N-1) w_(j+N-1) + ... + c_0 w_j = 0.
// Its coefficients by least squares over the available vectors, the polynomial's largest root
// modulus |mu| (polynomial_roots.hpp), and log |mu| / (p T) is the exponent: exact, also for a
// complex pair of Floquet multipliers, where the tangent vector rotates and its growth per
// period oscillates forever.
#pragma once

#include <math.h>

#include "kernels/hd.hpp"
#include "kernels/polynomial_roots.hpp"

namespace odeatlas {

/// The exponent from the tangent vectors at section samples last - J p, ..., last - p, last (as
/// many as lie at or after `first`, at least N + 1). `direction(k, c)`: component c of the unit
/// tangent vector at sample k; `growth(k)`: log of its true length (the vector is
/// exp(growth) * direction). NaN when the vectors do not determine the recurrence: too few, or
/// spanning fewer than N directions (the vector has aligned with one Floquet direction; its
/// growth per period is then the exponent).
template <int N, class Direction, class Growth>
ODEATLAS_HD double floquet_exponent(const Direction& direction, const Growth& growth, long long first, long long last,
                                    int p, double section_period) {
  const long long J = (last - first) / p;
  if (J < N) return NAN;
  const long long k0 = last - J * p;
  // Scaled vectors s_j = w_j / (|w_0| rho^j) with rho the mean growth per step: O(1) lengths
  // whatever the multipliers; their recurrence has the roots mu / rho.
  const double mean_growth = (growth(last) - growth(k0)) / static_cast<double>(J);
  auto growth_factor = [&](long long j) { return exp(growth(k0 + j * p) - growth(k0) - static_cast<double>(j) * mean_growth); };
  double a[N][N] = {}, b[N] = {};  // normal equations of min sum_j |s_(j+N) + sum_i d_i s_(j+i)|^2
  double scales[N + 1];  // growth factors of vectors j .. j + N: slid by one per j, each computed once
  for (int i = 0; i < N; ++i) scales[i + 1] = growth_factor(i);
  for (long long j = 0; j + N <= J; ++j) {
    for (int i = 0; i < N; ++i) scales[i] = scales[i + 1];
    scales[N] = growth_factor(j + N);
    for (int c = 0; c < N; ++c) {
      double s[N + 1];
      for (int i = 0; i <= N; ++i) s[i] = scales[i] * direction(k0 + (j + i) * p, c);
      for (int r = 0; r < N; ++r) {
        for (int q = 0; q < N; ++q) a[r][q] += s[r] * s[q];
        b[r] -= s[r] * s[N];
      }
    }
  }
  double scale = 0;
  for (int r = 0; r < N; ++r) scale = a[r][r] > scale ? a[r][r] : scale;
  for (int col = 0; col < N; ++col) {  // Gaussian elimination, partial pivoting
    int pivot = col;
    for (int r = col + 1; r < N; ++r)
      if (fabs(a[r][col]) > fabs(a[pivot][col])) pivot = r;
    if (!(fabs(a[pivot][col]) > 1e-14 * scale)) return NAN;
    for (int q = 0; q < N; ++q) {
      const double t = a[col][q];
      a[col][q] = a[pivot][q];
      a[pivot][q] = t;
    }
    const double t = b[col];
    b[col] = b[pivot];
    b[pivot] = t;
    for (int r = col + 1; r < N; ++r) {
      const double f = a[r][col] / a[col][col];
      for (int q = col; q < N; ++q) a[r][q] -= f * a[col][q];
      b[r] -= f * b[col];
    }
  }
  double d[N];
  for (int r = N - 1; r >= 0; --r) {
    double v = b[r];
    for (int q = r + 1; q < N; ++q) v -= a[r][q] * d[q];
    d[r] = v / a[r][r];
  }
  const double largest = largest_root_modulus<N>(d);
  if (!(largest > 0)) return NAN;
  return (mean_growth + log(largest)) / (p * section_period);
}

}  // namespace odeatlas

// Cheaper forms of the double-precision functions right-hand sides call most, measured on the
// H100 (docs/performance.md, per SM per clock): pow 0.49, exp 2.7, log 1.2, sin 2, sincospi 1.6.
#pragma once

#include <math.h>

#include "kernels/hd.hpp"

namespace odeatlas {

/// sin(pi x) and cos(pi x) together: one sincospi on the GPU (exact argument reduction, about
/// as fast as one sin), sincos of pi x on the host.
ODEATLAS_HD void sincos_pi(double x, double& s, double& c) {
#if defined(__CUDA_ARCH__)
  ::sincospi(x, &s, &c);
#else
  ::sincos(M_PI * x, &s, &c);
#endif
}

/// x^p for x > 0 as exp(p log x): a third of pow's cost (pow also handles x <= 0, infinities
/// and exact integer powers), within a few ulps of it. Works for dual numbers too.
template <class S>
ODEATLAS_HD S positive_power(const S& x, double p) {
  return exp(p * log(x));
}

}  // namespace odeatlas

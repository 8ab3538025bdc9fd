// Fixed-size value arrays that live in registers on the GPU (compile-time sizes, constant indices).
#pragma once

#include "kernels/hd.hpp"

namespace odeatlas {

/// A state vector (or any small array) of compile-time length N; the element type is double,
/// or a dual number when a model's right-hand side is differentiated (kernels/dual.hpp).
template <int N, class T = double>
struct Vec {
  T v[N];
  ODEATLAS_HD T& operator[](int i) { return v[i]; }
  ODEATLAS_HD const T& operator[](int i) const { return v[i]; }
  static constexpr int size = N;
};

/// A fixed array that may be empty (models without events keep zero-length counters);
/// one element is reserved so that the type stays valid C++ when N == 0.
template <class T, int N>
struct FixedArray {
  T v[N > 0 ? N : 1];
  ODEATLAS_HD constexpr T& operator[](int i) { return v[i]; }
  ODEATLAS_HD constexpr const T& operator[](int i) const { return v[i]; }
};

ODEATLAS_HD bool is_finite(double x) { return x - x == 0.0; }

template <int N>
ODEATLAS_HD bool all_finite(const Vec<N>& y) {
  bool ok = true;
  ODEATLAS_UNROLL
  for (int i = 0; i < N; ++i) ok = ok && is_finite(y[i]);
  return ok;
}

ODEATLAS_HD double abs_value(double x) { return x < 0 ? -x : x; }
ODEATLAS_HD double max_value(double a, double b) { return a > b ? a : b; }
ODEATLAS_HD double min_value(double a, double b) { return a < b ? a : b; }

}  // namespace odeatlas

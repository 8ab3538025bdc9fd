// The Floquet exponent of a periodic orbit from its tangent vectors (kernels/floquet.hpp) and
// the root finder under it (kernels/polynomial_roots.hpp), against sequences with known
// multipliers: real, complex pairs, three dimensions, renormalised vectors, degenerate starts.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kernels/floquet.hpp"

namespace odeatlas {
namespace {

TEST(PolynomialRoots, LargestModulusOfKnownRoots) {
  EXPECT_NEAR(largest_root_modulus<1>({-0.7}), 0.7, 1e-15);
  EXPECT_NEAR(largest_root_modulus<2>({1.0, 0.0}), 1.0, 1e-14);          // z^2 + 1: +-i
  EXPECT_NEAR(largest_root_modulus<2>({0.1, -0.7}), 0.5, 1e-14);         // (z - 0.5)(z - 0.2)
  EXPECT_NEAR(largest_root_modulus<2>({4.0, -4.0}), 2.0, 1e-7);          // (z - 2)^2: a double root
  EXPECT_NEAR(largest_root_modulus<2>({1e-20, 0.0}), 1e-10, 1e-22);      // tiny complex pair
  // (z + 0.1)(z^2 - 1.8 cos(1) z + 0.81): a complex pair of modulus 0.9 and a real root
  const double c = 1.8 * std::cos(1.0);
  EXPECT_NEAR(largest_root_modulus<3>({0.081, 0.81 - 0.1 * c, 0.1 - c}), 0.9, 1e-13);
  // (z - 3)(z^2 + z + 1): the real root dominates a pair on the unit circle
  EXPECT_NEAR(largest_root_modulus<3>({-3.0, -2.0, -2.0}), 3.0, 1e-13);
}

/// Samples k = 0..count-1 of w_(k+1) = A w_k, stored as unit directions and log lengths, with the
/// vector renormalised whenever it grows or shrinks past 1e3 (as the variational run does).
struct Sequence {
  std::vector<std::vector<double>> directions;
  std::vector<double> growth;
  double direction(long long k, int c) const { return directions[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)]; }
  double log_length(long long k) const { return growth[static_cast<std::size_t>(k)]; }
};

Sequence iterate(const std::vector<std::vector<double>>& a, std::vector<double> w, int count) {
  Sequence s;
  double log_scale = 0;
  const std::size_t n = w.size();
  for (int k = 0; k < count; ++k) {
    double length = 0;
    for (double x : w) length += x * x;
    length = std::sqrt(length);
    std::vector<double> unit(n);
    for (std::size_t i = 0; i < n; ++i) unit[i] = w[i] / length;
    s.directions.push_back(unit);
    s.growth.push_back(log_scale + std::log(length));
    if (length > 1e3 || length < 1e-3) {
      log_scale += std::log(length);
      w = unit;
    }
    std::vector<double> next(n, 0.0);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) next[i] += a[i][j] * w[j];
    w = next;
  }
  return s;
}

template <int N>
double exponent_of(const Sequence& s, long long first, long long last, int p, double period) {
  auto direction = [&](long long k, int c) { return s.direction(k, c); };
  auto growth = [&](long long k) { return s.log_length(k); };
  return floquet_exponent<N>(direction, growth, first, last, p, period);
}

/// r R(theta) in a skewed basis: multipliers r e^(+-i theta).
std::vector<std::vector<double>> rotation(double r, double theta) {
  const double c = r * std::cos(theta), s = r * std::sin(theta);
  // B R B^-1 with B = [[1, 0.3], [0, 1]]
  return {{c + 0.3 * s, -s - 0.3 * (c + 0.3 * s) + 0.3 * c}, {s, c - 0.3 * s}};
}

TEST(FloquetExponent, ComplexPairIsExactWhereTheGrowthOscillates) {
  const double T = 0.5, r = 0.8, theta = 0.7;
  const Sequence s = iterate(rotation(r, theta), {1.0, 0.2}, 24);
  EXPECT_NEAR(exponent_of<2>(s, 0, 23, 1, T), std::log(r) / T, 1e-12);
  EXPECT_NEAR(exponent_of<2>(s, 12, 23, 1, T), std::log(r) / T, 1e-12);  // any part of the window
  // the growth per step oscillates: its spread is far from settled
  double low = 1e9, high = -1e9;
  for (int k = 1; k < 24; ++k) {
    const double e = (s.growth[k] - s.growth[k - 1]) / T;
    low = std::min(low, e);
    high = std::max(high, e);
  }
  EXPECT_GT(high - low, 0.1);
}

TEST(FloquetExponent, EveryPthSampleOfALongerPeriod) {
  // period 3: only samples last, last - 3, ... belong to the sequence; the others are noise
  const double T = 2.0, r = 1.5, theta = 2.0;
  const Sequence orbit = iterate(rotation(r, theta), {0.3, 1.0}, 8);
  Sequence s;
  for (int k = 0; k < 24; ++k) {
    s.directions.push_back({std::sin(37.0 * k), std::cos(11.0 * k)});
    s.growth.push_back(std::cos(5.0 * k));
  }
  for (int j = 0; j < 8; ++j) {  // sample 23 - 3 (7 - j)
    s.directions[static_cast<std::size_t>(2 + 3 * j)] = orbit.directions[static_cast<std::size_t>(j)];
    s.growth[static_cast<std::size_t>(2 + 3 * j)] = orbit.growth[static_cast<std::size_t>(j)];
  }
  EXPECT_NEAR(exponent_of<2>(s, 0, 23, 3, T), std::log(r) / (3 * T), 1e-12);
}

TEST(FloquetExponent, ThreeDimensionsWithARealRootUnderAPair) {
  // block diag(0.95 R(1), -0.4) in a skewed basis
  const double c = 0.95 * std::cos(1.0), s = 0.95 * std::sin(1.0);
  const std::vector<std::vector<double>> d = {{c, -s, 0}, {s, c, 0}, {0, 0, -0.4}};
  const std::vector<std::vector<double>> b = {{1, 0.2, 0.1}, {0, 1, 0.5}, {0.3, 0, 1}};
  // A = B D B^-1, by solving with the inverse computed numerically
  const double det = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1]) - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0]) +
                     b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
  std::vector<std::vector<double>> inv(3, std::vector<double>(3));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const int r0 = (j + 1) % 3, r1 = (j + 2) % 3, c0 = (i + 1) % 3, c1 = (i + 2) % 3;
      inv[i][j] = (b[r0][c0] * b[r1][c1] - b[r0][c1] * b[r1][c0]) / det;
    }
  std::vector<std::vector<double>> a(3, std::vector<double>(3, 0.0));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) a[i][j] += b[i][k] * d[k][l] * inv[l][j];
  const Sequence seq = iterate(a, {1.0, 0.5, -0.7}, 20);
  EXPECT_NEAR(exponent_of<3>(seq, 0, 19, 1, 1.0), std::log(0.95), 1e-11);
}

TEST(FloquetExponent, RealMultipliersAndRenormalisedVectors) {
  // diag(50, 0.1) skewed: the vector grows past the renormalisation bound every two steps
  const std::vector<std::vector<double>> a = {{50.0, 0.3 * (0.1 - 50.0)}, {0.0, 0.1}};
  const Sequence s = iterate(a, {0.2, 1.0}, 8);
  EXPECT_NEAR(exponent_of<2>(s, 0, 7, 1, 0.25), std::log(50.0) / 0.25, 1e-9);
}

TEST(FloquetExponent, UndeterminedWithoutEnoughDirections) {
  const std::vector<std::vector<double>> a = {{0.5, 0.0}, {0.0, 0.2}};
  EXPECT_TRUE(std::isnan(exponent_of<2>(iterate(a, {1.0, 0.0}, 12), 0, 11, 1, 1.0)));  // an eigenvector
  EXPECT_TRUE(std::isnan(exponent_of<2>(iterate(rotation(0.8, 0.7), {1.0, 0.0}, 12), 10, 11, 1, 1.0)));  // 2 vectors
  EXPECT_TRUE(std::isnan(exponent_of<2>(iterate(rotation(0.8, 0.7), {1.0, 0.0}, 12), 0, 11, 6, 1.0)));  // period 6: 2
}

}  // namespace
}  // namespace odeatlas

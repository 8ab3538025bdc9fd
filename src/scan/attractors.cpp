// Multistability: which ensemble members of a grid point share an attractor.
#include "src/scan/attractors.hpp"

#include <cmath>

namespace odeatlas {
namespace {

/// Component c of the j-th last kept section point (j = 0: the last) of problem i.
double point(const BatchResult& b, long long n, int dim, int slots, long long i, int j, int c) {
  const int count = b.get<Output::section_counts>()[static_cast<std::size_t>(i)];
  const int slot = ((count - 1 - j) % slots + slots) % slots;
  return b.get<Output::sections>()[(static_cast<std::size_t>(slot) * static_cast<std::size_t>(dim) + static_cast<std::size_t>(c)) *
                       static_cast<std::size_t>(n) + static_cast<std::size_t>(i)];
}

bool same_orbit(const BatchResult& b, long long n, int dim, int compared, int slots, long long x, long long y, int p,
                double tol) {
  for (int shift = 0; shift < p; ++shift) {
    bool all = true;
    for (int j = 0; j < p && all; ++j)
      for (int c = 0; c < compared && all; ++c) {
        const double u = point(b, n, dim, slots, x, j, c), v = point(b, n, dim, slots, y, (j + shift) % p, c);
        all = std::fabs(u - v) <= tol * std::max(1.0, std::fabs(u));
      }
    if (all) return true;
  }
  return false;
}

}  // namespace

Attractors group_attractors(const BatchResult& b, int members, int system_dimension, int section_slots, double tolerance) {
  const long long n = static_cast<long long>(b.get<Output::status>().size());
  const long long points = n / members;
  Attractors a;
  a.index.assign(static_cast<std::size_t>(n), -1);
  a.count.assign(static_cast<std::size_t>(points), 0);
  a.share.assign(static_cast<std::size_t>(n), NAN);
  for (long long g = 0; g < points; ++g) {
    std::vector<long long> representative;  // first member of each attractor
    std::vector<int> on;
    for (int m = 0; m < members; ++m) {
      const long long i = g * members + m;
      const int p = b.get<Output::period>()[static_cast<std::size_t>(i)];
      if (p < 1 || b.get<Output::status>()[static_cast<std::size_t>(i)] != 0 || b.get<Output::section_counts>()[static_cast<std::size_t>(i)] < p) continue;
      int k = 0;
      for (; k < static_cast<int>(representative.size()); ++k) {
        const long long r = representative[static_cast<std::size_t>(k)];
        if (b.get<Output::period>()[static_cast<std::size_t>(r)] == p &&
            same_orbit(b, n, b.dimension, system_dimension, section_slots, i, r, p, tolerance))
          break;
      }
      if (k == static_cast<int>(representative.size())) {
        representative.push_back(i);
        on.push_back(0);
      }
      ++on[static_cast<std::size_t>(k)];
      a.index[static_cast<std::size_t>(i)] = k;
    }
    a.count[static_cast<std::size_t>(g)] = static_cast<int>(representative.size());
    for (std::size_t k = 0; k < on.size(); ++k)
      a.share[static_cast<std::size_t>(g * members) + k] = double(on[k]) / members;
  }
  return a;
}

}  // namespace odeatlas

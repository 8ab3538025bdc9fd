// Lowest minima of a grid (see focal_points.hpp).
#include "src/analysis/focal_points.hpp"

#include <algorithm>
#include <cmath>

namespace odeatlas {

std::vector<GridMinimum> find_minima(const std::vector<double>& v, std::size_t nx, std::size_t ny, double radius,
                                     std::size_t count) {
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < v.size(); ++k)
    if (!std::isnan(v[k])) order.push_back(k);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b] || (v[a] == v[b] && a < b); });
  std::vector<GridMinimum> found;
  for (std::size_t k : order) {
    if (found.size() >= count) break;
    const double x = static_cast<double>(k % nx), y = static_cast<double>(k / nx);
    bool near = false;
    for (const GridMinimum& m : found) near = near || std::hypot(m.x - x, m.y - y) < radius;
    if (near) continue;
    double sx = 0, sy = 0, n = 0;
    for (long long dy = -2; dy <= 2; ++dy)
      for (long long dx = -2; dx <= 2; ++dx) {
        const long long i = static_cast<long long>(x) + dx, j = static_cast<long long>(y) + dy;
        if (i < 0 || j < 0 || i >= static_cast<long long>(nx) || j >= static_cast<long long>(ny)) continue;
        if (v[static_cast<std::size_t>(j) * nx + static_cast<std::size_t>(i)] != v[k]) continue;
        sx += static_cast<double>(i);
        sy += static_cast<double>(j);
        n += 1;
      }
    found.push_back({sx / n, sy / n, v[k]});
  }
  return found;
}

}  // namespace odeatlas

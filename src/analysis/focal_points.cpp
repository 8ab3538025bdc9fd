// Lowest minima of a grid (see focal_points.hpp).
#include "src/analysis/focal_points.hpp"

#include <algorithm>
#include <cmath>

namespace odeatlas {

std::vector<GridMinimum> find_minima(const std::vector<double>& v, std::size_t nx, std::size_t ny, double radius,
                                     std::size_t count) {
  const long long w = static_cast<long long>(nx), h = static_cast<long long>(ny);
  auto at = [&](long long i, long long j) {
    return i < 0 || j < 0 || i >= w || j >= h ? NAN : v[static_cast<std::size_t>(j * w + i)];
  };
  // Local minima: no lower neighbour among the 8 (NaN neighbours do not count).
  std::vector<std::size_t> order;
  for (long long j = 0; j < h; ++j)
    for (long long i = 0; i < w; ++i) {
      const double c = at(i, j);
      if (std::isnan(c)) continue;
      bool lowest = true;
      for (long long dj = -1; dj <= 1 && lowest; ++dj)
        for (long long di = -1; di <= 1; ++di)
          if (at(i + di, j + dj) < c) lowest = false;
      if (lowest) order.push_back(static_cast<std::size_t>(j * w + i));
    }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b] || (v[a] == v[b] && a < b); });
  std::vector<GridMinimum> found;
  for (std::size_t k : order) {
    if (found.size() >= count) break;
    // A flat minimum is the middle of its connected cells of the same value (within 2 cells).
    const long long i0 = static_cast<long long>(k) % w, j0 = static_cast<long long>(k) / w;
    std::vector<std::pair<long long, long long>> plateau = {{i0, j0}};
    for (std::size_t q = 0; q < plateau.size(); ++q)
      for (long long dj = -1; dj <= 1; ++dj)
        for (long long di = -1; di <= 1; ++di) {
          const long long i = plateau[q].first + di, j = plateau[q].second + dj;
          if (std::abs(i - i0) > 2 || std::abs(j - j0) > 2 || !(at(i, j) == v[k])) continue;
          if (std::find(plateau.begin(), plateau.end(), std::make_pair(i, j)) == plateau.end()) plateau.push_back({i, j});
        }
    double sx = 0, sy = 0;
    for (const auto& [i, j] : plateau) {
      sx += static_cast<double>(i);
      sy += static_cast<double>(j);
    }
    const GridMinimum m{sx / static_cast<double>(plateau.size()), sy / static_cast<double>(plateau.size()), v[k]};
    bool near = false;
    for (const GridMinimum& f : found) near = near || std::hypot(f.x - m.x, f.y - m.y) < radius;
    if (!near) found.push_back(m);
  }
  return found;
}

}  // namespace odeatlas

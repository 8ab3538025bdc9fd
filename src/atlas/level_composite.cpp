// The composite of an adaptive scan's levels (see level_composite.hpp).
#include "src/atlas/level_composite.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "src/atlas/atlas.hpp"
#include "src/refine/atlas_levels.hpp"

namespace odeatlas {
namespace {

/// The axis on the lattice `scale` times finer: coordinates between the level-0 ones.
GridAxis finer(const GridAxis& a, long long scale) {
  GridAxis f = a;
  f.size = (a.size - 1) * static_cast<std::size_t>(scale) + 1;
  f.values.clear();
  for (std::size_t i = 0; i < f.size && !a.values.empty(); ++i)
    f.values.push_back(a.coordinate(static_cast<double>(i) / static_cast<double>(scale)));
  return f;
}

}  // namespace

void compose_levels(hid_t file, const FieldQuery& q, FieldGrid& grid, const LevelValues& level_values) {
  const int stored = refine::stored_batches(file);
  if (stored == 0 || q.finest_level == 0) return;
  const refine::StoredRefinement r = refine::stored_refinement(file);
  if (grid.y.name != r.axes.at(0) || grid.x.name != r.axes.at(1)) {
    spdlog::info("{}: its refined levels are over {} x {}, not the dimensions drawn: level 0 alone", q.atlas, r.axes[0], r.axes[1]);
    return;
  }
  const long long na = static_cast<long long>(grid.y.size), nb = static_cast<long long>(grid.x.size);
  const refine::Levels levels = refine::stored_levels(file, na, nb, r.factor, stored, q.finest_level < 0 ? 30 : q.finest_level);
  const int top = levels.count() - 1;
  std::vector<long long> scale(static_cast<std::size_t>(top) + 1, 1);
  for (int k = 1; k <= top; ++k) scale[static_cast<std::size_t>(k)] = scale[static_cast<std::size_t>(k) - 1] * r.factor;
  const long long finest = scale.back(), rows = levels.size_a(top), cols = levels.size_b(top);
  std::vector<double> fine(static_cast<std::size_t>(rows * cols), NAN);
  std::vector<char> computed(fine.size(), 0);
  const auto at = [&](long long i, long long j) { return static_cast<std::size_t>(i * cols + j); };
  for (long long i = 0; i < na; ++i)
    for (long long j = 0; j < nb; ++j) {
      fine[at(i * finest, j * finest)] = grid.at(static_cast<std::size_t>(i), static_cast<std::size_t>(j));
      computed[at(i * finest, j * finest)] = 1;
    }
  // Per level, which of its cells exist (level 0: all).
  std::vector<std::vector<char>> has_cell(static_cast<std::size_t>(top) + 1);
  for (int k = 0; k <= top; ++k) {
    const long long ca = levels.size_a(k) - 1, cb = levels.size_b(k) - 1;
    std::vector<char>& cells = has_cell[static_cast<std::size_t>(k)];
    cells.assign(static_cast<std::size_t>(ca * cb), k == 0 ? 1 : 0);
    if (k > 0)
      for (const refine::LatticeIndex& c : levels.cells(k)) cells[static_cast<std::size_t>(c.i * cb + c.j)] = 1;
  }
  // Every batch's points, at their places on the finest lattice.
  for (int b = 1; b <= levels.batch_count(); ++b) {
    const long long s = finest / scale[static_cast<std::size_t>(levels.level_of(b))];
    const std::vector<double> values = level_values(b);
    if (static_cast<long long>(values.size()) != levels.point_count(b))
      throw std::runtime_error(q.atlas + ": " + level_group(b) + " holds " + std::to_string(values.size()) + " values for " +
                               std::to_string(levels.point_count(b)) + " points");
    for (long long p = 0; p < levels.point_count(b); ++p) {
      const refine::LatticeIndex l = levels.point(b, p);
      fine[at(l.i * s, l.j * s)] = values[static_cast<std::size_t>(p)];
      computed[at(l.i * s, l.j * s)] = 1;
    }
  }
  // Every lattice point: the finest level whose cell holds it; a point no level computed takes
  // its nearest corner of that cell.
  std::vector<int> covering(fine.size(), 0);
  for (long long i = 0; i < rows; ++i)
    for (long long j = 0; j < cols; ++j)
      for (int k = top; k >= 0; --k) {
        const long long s = finest / scale[static_cast<std::size_t>(k)], cb = levels.size_b(k) - 1;
        const long long ci = std::min(i / s, levels.size_a(k) - 2), cj = std::min(j / s, cb - 1);
        if (!has_cell[static_cast<std::size_t>(k)][static_cast<std::size_t>(ci * cb + cj)]) continue;
        covering[at(i, j)] = k;
        if (!computed[at(i, j)]) {
          const long long ri = std::min(ci + 1, (i + s / 2) / s), rj = std::min(cj + 1, (j + s / 2) / s);
          fine[at(i, j)] = fine[at(ri * s, rj * s)];
        }
        break;
      }
  grid.y = finer(grid.y, finest);
  grid.x = finer(grid.x, finest);
  grid.values = std::move(fine);
  grid.level = std::move(covering);
  grid.selection += (grid.selection.empty() ? "" : ", ") + std::string("levels 0..") + std::to_string(top);
}

}  // namespace odeatlas

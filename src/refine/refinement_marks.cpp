// Marking the cells of the next batch (see refinement_marks.hpp).
#include "src/refine/refinement_marks.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

namespace odeatlas::refine {
namespace {

/// Up to factor + 1 points of a cell (its corners, or the points along an edge), found.
struct CellPoints {
  PointAt at[17];
  std::size_t n = 0;
  void add(const Levels& levels, int level, LatticeIndex p) {
    const std::optional<PointAt> f = levels.find(level, p);
    if (!f) throw std::logic_error("a point of a cell of the level has no problem");
    at[n++] = *f;
  }
};

/// Whether any rule in any slice marks the points.
bool any_marks(const MarkRules& r, const FieldValue& value, const CellPoints& points) {
  double v[17];
  for (std::size_t rule = 0; rule < r.rules.size(); ++rule)
    for (long long s = 0; s < r.slices; ++s) {
      for (std::size_t k = 0; k < points.n; ++k) v[k] = value(rule, points.at[k], s);
      if (marks(r.rules[rule], v, points.n)) return true;
    }
  return false;
}

}  // namespace

std::optional<NextBatch> next_batch(const Levels& levels, const MarkRules& r, const FieldValue& value) {
  std::map<int, std::vector<LatticeIndex>> wanted;  // by the level of the cells
  const int f = levels.factor(), top = std::min(levels.count(), r.finest_level);
  for (int level = 0; level < top; ++level) {
    const std::vector<LatticeIndex>& marked = levels.marked(level);
    const auto is_marked = [&](const LatticeIndex& c) { return std::binary_search(marked.begin(), marked.end(), c); };
    for (const LatticeIndex& c : levels.cells(level)) {
      if (is_marked(c)) continue;
      CellPoints corners;
      for (const LatticeIndex& p : {c, LatticeIndex{c.i + 1, c.j}, LatticeIndex{c.i, c.j + 1}, LatticeIndex{c.i + 1, c.j + 1}})
        corners.add(levels, level, p);
      if (any_marks(r, value, corners)) wanted[level].push_back(c);
    }
    if (!r.follow) continue;
    for (const LatticeIndex& c : marked) {
      const LatticeIndex neighbours[4] = {{c.i - 1, c.j}, {c.i + 1, c.j}, {c.i, c.j - 1}, {c.i, c.j + 1}};
      for (int side = 0; side < 4; ++side) {
        const LatticeIndex n = neighbours[side];
        if (n.i < 0 || n.j < 0 || n.i + 1 >= levels.size_a(level) || n.j + 1 >= levels.size_b(level) || is_marked(n)) continue;
        // The shared edge's points on the finer lattice, corner to corner.
        CellPoints edge;
        const bool across_i = side < 2;  // the edge runs along j
        const long long fixed = across_i ? (side == 0 ? c.i : c.i + 1) * f : (side == 2 ? c.j : c.j + 1) * f;
        for (int k = 0; k <= f; ++k) edge.add(levels, level + 1, across_i ? LatticeIndex{fixed, c.j * f + k} : LatticeIndex{c.i * f + k, fixed});
        if (!any_marks(r, value, edge)) continue;
        // The neighbour, or the cell of the finest level that holds it.
        int at = level;
        LatticeIndex cell = n;
        while (!levels.is_cell(at, cell)) {
          cell = {cell.i / f, cell.j / f};
          --at;
        }
        wanted[at].push_back(cell);
      }
    }
  }
  for (auto& [level, cells] : wanted) {
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    if (!cells.empty()) return NextBatch{level + 1, std::move(cells)};
  }
  return std::nullopt;
}

}  // namespace odeatlas::refine

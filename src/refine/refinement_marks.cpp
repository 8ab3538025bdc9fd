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

bool is_marked(const Levels& levels, int level, const LatticeIndex& c) {
  const std::vector<LatticeIndex>& m = levels.marked(level);
  return std::binary_search(m.begin(), m.end(), c);
}

}  // namespace

void Marker::take_cell(const Levels& levels, int level, LatticeIndex c, const FieldValue& value) {
  CellPoints corners;
  for (const LatticeIndex& p : {c, LatticeIndex{c.i + 1, c.j}, LatticeIndex{c.i, c.j + 1}, LatticeIndex{c.i + 1, c.j + 1}})
    corners.add(levels, level, p);
  if (any_marks(rules_, value, corners)) by_corners_[static_cast<std::size_t>(level)].insert(c);
}

void Marker::take(const Levels& levels, int batch, const FieldValue& value) {
  const std::size_t size = static_cast<std::size_t>(std::max(rules_.finest_level, 1));
  by_corners_.resize(size);
  by_edges_.resize(size);
  const int f = levels.factor();
  if (batch == 0) {
    for (const LatticeIndex& c : levels.cells(0)) take_cell(levels, 0, c, value);
    return;
  }
  const Batch& b = levels.batch(batch);
  const int parent = b.level - 1;
  for (const LatticeIndex& c : b.cells) {
    by_corners_[static_cast<std::size_t>(parent)].erase(c);
    by_edges_[static_cast<std::size_t>(parent)].erase(c);
  }
  // The new cells of the batch's level: their corners.
  if (b.level < rules_.finest_level)
    for (const LatticeIndex& c : levels.blocks(b.cells)) take_cell(levels, b.level, c, value);
  if (!rules_.follow) return;
  // The marked cells' edges with unmarked neighbours, on the finer lattice, corner to corner.
  for (const LatticeIndex& c : b.cells) {
    const LatticeIndex neighbours[4] = {{c.i - 1, c.j}, {c.i + 1, c.j}, {c.i, c.j - 1}, {c.i, c.j + 1}};
    for (int side = 0; side < 4; ++side) {
      const LatticeIndex n = neighbours[side];
      if (n.i < 0 || n.j < 0 || n.i + 1 >= levels.size_a(parent) || n.j + 1 >= levels.size_b(parent) || is_marked(levels, parent, n))
        continue;
      CellPoints edge;
      const bool across_i = side < 2;  // the edge runs along j
      const long long fixed = across_i ? (side == 0 ? c.i : c.i + 1) * f : (side == 2 ? c.j : c.j + 1) * f;
      for (int k = 0; k <= f; ++k)
        edge.add(levels, b.level, across_i ? LatticeIndex{fixed, c.j * f + k} : LatticeIndex{c.i * f + k, fixed});
      if (any_marks(rules_, value, edge)) by_edges_[static_cast<std::size_t>(parent)].insert(n);
    }
  }
}

std::optional<NextBatch> Marker::next(const Levels& levels) const {
  std::map<int, std::set<LatticeIndex>> wanted;  // by the level of the cells
  const int f = levels.factor();
  for (std::size_t level = 0; level < by_corners_.size(); ++level) {
    if (!by_corners_[level].empty()) wanted[static_cast<int>(level)].insert(by_corners_[level].begin(), by_corners_[level].end());
    // A neighbour the front reached, or the cell of the finest level that holds it.
    for (LatticeIndex cell : by_edges_[level]) {
      int at = static_cast<int>(level);
      while (!levels.is_cell(at, cell)) {
        cell = {cell.i / f, cell.j / f};
        --at;
      }
      wanted[at].insert(cell);
    }
  }
  if (wanted.empty()) return std::nullopt;
  const auto& [level, cells] = *wanted.begin();
  return NextBatch{level + 1, std::vector<LatticeIndex>(cells.begin(), cells.end())};
}

std::optional<NextBatch> next_batch(const Levels& levels, const MarkRules& rules, const FieldValue& value) {
  Marker marker(rules);
  for (int b = 0; b <= levels.batch_count(); ++b) marker.take(levels, b, value);
  return marker.next(levels);
}

}  // namespace odeatlas::refine

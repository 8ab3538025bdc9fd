// Following open line ends on finer lattices (see line_tracing.hpp).
#include "src/analysis/line_tracing.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <tuple>
#include <utility>

namespace odeatlas {

namespace {

/// An edge of a lattice at some resolution, in that resolution's integer coordinates.
using Key = std::tuple<bool, long long, long long>;  // vertical, iy, ix

Key key_of(const GridEdge& e, long long y0, long long x0) {
  return {e.vertical, y0 + static_cast<long long>(e.iy), x0 + static_cast<long long>(e.ix)};
}

/// The square between points (x, y) and (x + 1, y + 1) of a level's resolution.
struct Region {
  int level = 0;
  long long y = 0, x = 0;
  /// Its sides (0 bottom, 1 right, 2 top, 3 left) as edges of its level's resolution.
  Key side_key(int q) const {
    switch (q) {
      case 0: return {false, y, x};
      case 1: return {true, y, x + 1};
      case 2: return {false, y + 1, x};
      default: return {true, y, x};
    }
  }
  Region beside(int q) const {
    return {level, y + (q == 0 ? -1 : q == 2 ? 1 : 0), x + (q == 3 ? -1 : q == 1 ? 1 : 0)};
  }
};

/// The regions of `level` beside an edge (of that level's resolution, offset by (y0, x0)).
std::vector<Region> regions_beside(const GridEdge& e, int level, long long y0, long long x0) {
  const long long y = y0 + static_cast<long long>(e.iy), x = x0 + static_cast<long long>(e.ix);
  if (!e.vertical) return {{level, y - 1, x}, {level, y, x}};
  return {{level, y, x - 1}, {level, y, x}};
}

bool has_side(const Region& r, const Key& k) {
  for (int q = 0; q < 4; ++q)
    if (r.side_key(q) == k) return true;
  return false;
}

/// The regions that an open chain would enter next beyond its ends (away from its next crossing;
/// both sides of a one-crossing chain).
std::vector<Region> regions_ahead(const CrossingChain& chain, int level, long long y0, long long x0) {
  std::vector<Region> out;
  if (chain.closed) return out;
  const std::size_t n = chain.crossings.size();
  for (int end = 0; end < 2; ++end) {
    const GridEdge& e = chain.crossings[end == 0 ? 0 : n - 1].edge;
    for (const Region& r : regions_beside(e, level, y0, x0))
      if (n < 2 || !has_side(r, key_of(chain.crossings[end == 0 ? 1 : n - 2].edge, y0, x0))) out.push_back(r);
    if (n == 1) break;
  }
  return out;
}

/// Joins pieces that end where another begins or ends (the blocks' lattices share their sides,
/// so a line through two blocks is two pieces with one point in common). Where three or more
/// pieces meet, none is joined.
std::vector<Polyline> join_pieces(const std::vector<Polyline>& pieces) {
  const auto key = [](const GridPoint& p) { return std::make_pair(std::llround(p.x * 1e9), std::llround(p.y * 1e9)); };
  std::map<std::pair<long long, long long>, std::vector<std::size_t>> ends;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const Polyline& p = pieces[i];
    if (p.size() > 2 && key(p.front()) == key(p.back())) continue;  // closed
    ends[key(p.front())].push_back(i);
    ends[key(p.back())].push_back(i);
  }
  std::vector<char> used(pieces.size(), 0);
  const auto unused_partner = [&](const GridPoint& p) -> long long {  // the other piece ending at p
    const auto it = ends.find(key(p));
    if (it == ends.end() || it->second.size() != 2) return -1;
    for (std::size_t k : it->second)
      if (!used[k]) return static_cast<long long>(k);
    return -1;
  };
  std::vector<Polyline> out;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    if (used[i]) continue;
    used[i] = 1;
    Polyline line = pieces[i];
    for (int direction = 0; direction < 2; ++direction) {  // grow at the back, then (reversed) at the front
      for (long long j = unused_partner(line.back()); j >= 0; j = unused_partner(line.back())) {
        Polyline next = pieces[static_cast<std::size_t>(j)];
        used[static_cast<std::size_t>(j)] = 1;
        if (key(next.front()) != key(line.back())) std::reverse(next.begin(), next.end());
        line.insert(line.end(), next.begin() + 1, next.end());
      }
      std::reverse(line.begin(), line.end());
    }
    out.push_back(std::move(line));
  }
  return out;
}

}  // namespace

TracedLines trace_line_ends(const FieldGrid& grid, const std::vector<EdgeCrossing>& crossings, const JumpCriteria& c,
                            const LineTracingSettings& s, long long budget, const PointSampler& sample) {
  TracedLines out;
  const std::size_t nx = grid.x.size, ny = grid.y.size;
  if (nx < 2 || ny < 2 || s.lattice < 2 || s.levels < 1) return out;
  const long long L = s.lattice, side = L + 1;
  // Resolution of level l: 1 / L^l of a map cell. Regions of level l are the squares between
  // four points of that resolution (level 0: the map's 2 x 2 blocks of cells); each is sampled
  // on a lattice of the next resolution, whose crossings are the edges "marked" at level l + 1.
  std::vector<long long> resolution{1};
  for (int l = 0; l < s.levels; ++l) resolution.push_back(resolution.back() * L);
  std::vector<std::set<Key>> marked(static_cast<std::size_t>(s.levels) + 1), visited(static_cast<std::size_t>(s.levels));
  for (const EdgeCrossing& e : crossings) marked[0].insert(key_of(e.edge, 0, 0));
  // Within the map, and within a block of cells that all have values (an unfinished atlas's
  // problems not computed yet take part in nothing).
  const auto inside = [&](const Region& r) {
    const long long n = resolution[static_cast<std::size_t>(r.level)];
    if (r.x < 0 || r.y < 0 || r.x + 1 > (static_cast<long long>(nx) - 1) * n || r.y + 1 > (static_cast<long long>(ny) - 1) * n) return false;
    const std::size_t by = static_cast<std::size_t>(r.y / n), bx = static_cast<std::size_t>(r.x / n);
    return !std::isnan(grid.at(by, bx)) && !std::isnan(grid.at(by, bx + 1)) && !std::isnan(grid.at(by + 1, bx)) &&
           !std::isnan(grid.at(by + 1, bx + 1));
  };

  // The first wave: the block ahead of each open end of a line (both blocks of a one-crossing line).
  std::vector<Region> frontier;
  for (const CrossingChain& chain : chain_crossings(crossings, nx, ny)) {
    if (chain.crossings.size() < c.min_points || (chain.closed && chain.crossings.size() <= 8)) {
      // A speck: the one visible part of a strip thinner than a cell, perhaps; every block around it.
      ++out.specks;
      for (const EdgeCrossing& e : chain.crossings)
        for (const Region& r : regions_beside(e.edge, 0, 0, 0)) frontier.push_back(r);
    } else if (!chain.closed) {
      out.ends += 2;
      for (const Region& r : regions_ahead(chain, 0, 0, 0)) frontier.push_back(r);
    }
  }
  for (int wave = 0; wave < s.waves && !frontier.empty(); ++wave) {
    std::vector<Region> regions;
    for (const Region& r : frontier) {
      if (!inside(r) || visited[static_cast<std::size_t>(r.level)].count({false, r.y, r.x})) continue;
      if (out.problems + static_cast<long long>(regions.size() + 1) * side * side > budget) {
        out.budget_spent = true;
        break;
      }
      visited[static_cast<std::size_t>(r.level)].insert({false, r.y, r.x});
      regions.push_back(r);
    }
    if (regions.empty()) break;
    // Every region's lattice in one batch.
    std::vector<double> xs, ys;
    for (const Region& r : regions) {
      const double n = static_cast<double>(resolution[static_cast<std::size_t>(r.level) + 1]);
      for (long long j = 0; j < side; ++j)
        for (long long i = 0; i < side; ++i) {
          xs.push_back(grid.x.coordinate(static_cast<double>(r.x * L + i) / n));
          ys.push_back(grid.y.coordinate(static_cast<double>(r.y * L + j) / n));
        }
    }
    const std::vector<double> values = sample(xs, ys);
    out.problems += static_cast<long long>(xs.size());
    out.regions += regions.size();
    out.waves = wave + 1;
    std::vector<Region> next;
    for (std::size_t k = 0; k < regions.size(); ++k) {
      const Region& r = regions[k];
      const std::size_t fine_level = static_cast<std::size_t>(r.level) + 1;
      const double n = static_cast<double>(resolution[fine_level]);
      const std::vector<double> v(values.begin() + static_cast<long>(k * side * side), values.begin() + static_cast<long>((k + 1) * side * side));
      const std::vector<EdgeCrossing> fine = map_crossings(v, static_cast<std::size_t>(side), static_cast<std::size_t>(side), c);
      if (fine.empty()) continue;  // the line ends here, at the lattice's resolution too
      for (const EdgeCrossing& f : fine) marked[fine_level].insert(key_of(f.edge, r.y * L, r.x * L));
      for (const Polyline& l : link_crossings(fine, static_cast<std::size_t>(side), static_cast<std::size_t>(side), 2)) {
        Polyline p;
        for (const GridPoint& q : l) p.push_back({(static_cast<double>(r.x * L) + q.x) / n, (static_cast<double>(r.y * L) + q.y) / n});
        out.lines.push_back(std::move(p));
      }
      // Where the lines leave the region across a side not crossed at the region's level, the
      // region beyond; where they end inside it, the finer region ahead of the end.
      for (const CrossingChain& chain : chain_crossings(fine, static_cast<std::size_t>(side), static_cast<std::size_t>(side))) {
        for (const EdgeCrossing* end : {&chain.crossings.front(), &chain.crossings.back()}) {
          const GridEdge& e = end->edge;
          const int q = !e.vertical && e.iy == 0 ? 0 : e.vertical && static_cast<long long>(e.ix) == L ? 1
                        : !e.vertical && static_cast<long long>(e.iy) == L ? 2 : e.vertical && e.ix == 0 ? 3 : -1;
          if (q >= 0) {
            const Region beyond = r.beside(q);
            if (!marked[static_cast<std::size_t>(r.level)].count(r.side_key(q))) next.push_back(beyond);
          }
        }
        if (!chain.closed && static_cast<int>(fine_level) < s.levels)
          for (const Region& z : regions_ahead(chain, static_cast<int>(fine_level), r.y * L, r.x * L))
            if (z.x >= r.x * L && z.x < r.x * L + L && z.y >= r.y * L && z.y < r.y * L + L) next.push_back(z);
      }
    }
    spdlog::debug("line tracing wave {}: {} regions, {} problems", wave, regions.size(), xs.size());
    frontier = std::move(next);
  }
  // Pieces of one line through several regions made one; then the specks dropped, as on the map.
  std::vector<Polyline> joined = join_pieces(out.lines);
  out.lines.clear();
  for (Polyline& l : joined)
    if (l.size() >= c.min_points) out.lines.push_back(std::move(l));
  return out;
}

}  // namespace odeatlas

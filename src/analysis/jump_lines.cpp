// Jump-line extraction (see jump_lines.hpp).
#include "src/analysis/jump_lines.hpp"

#include <array>
#include <cmath>

namespace odeatlas {

namespace {

/// Samples a, b are neighbours, and before_a / after_b the next ones beyond them (NaN: none).
/// Beside a line the grazing side rises like a square root, so its first two samples may differ
/// by more than `jump` too: a pair counts only when its jump is at least the one on the far
/// side of its low sample.
bool straddles(double before_a, double a, double b, double after_b, const JumpCriteria& c) {
  if (std::isnan(a) || std::isnan(b)) return false;
  a = std::fabs(a);
  b = std::fabs(b);
  const double lo = std::fmin(a, b), hi = std::fmax(a, b);
  const double beyond_low = std::fabs(a <= b ? before_a : after_b);
  if (!std::isnan(beyond_low) && std::fabs(beyond_low - lo) > hi - lo) return false;
  return lo < c.zero && hi - lo > c.jump && lo < c.ratio * hi;
}

/// Crossings live on the edges between neighbouring cells: horizontal edge h(iy, ix) joins
/// (iy, ix) and (iy, ix + 1), vertical edge v(iy, ix) joins (iy, ix) and (iy + 1, ix).
struct EdgeGraph {
  std::size_t nx, ny;
  std::vector<char> marked;             // [horizontal edges..., vertical edges...]
  std::vector<double> offset;           // where along its edge the line crosses
  std::vector<std::array<long long, 2>> links;
  long long horizontal(std::size_t iy, std::size_t ix) const { return static_cast<long long>(iy * nx + ix); }
  long long vertical(std::size_t iy, std::size_t ix) const { return static_cast<long long>(ny * nx + iy * nx + ix); }
  long long id(const GridEdge& e) const { return e.vertical ? vertical(e.iy, e.ix) : horizontal(e.iy, e.ix); }
  GridEdge edge(long long e) const {
    const std::size_t n = static_cast<std::size_t>(e);
    if (n < ny * nx) return {n / nx, n % nx, false};
    const std::size_t m = n - ny * nx;
    return {m / nx, m % nx, true};
  }
  void link(long long a, long long b) {
    for (long long from : {a, b}) {
      auto& l = links[static_cast<std::size_t>(from)];
      (l[0] < 0 ? l[0] : l[1]) = from == a ? b : a;
    }
  }
};

/// Calls f(edge, before_a, a, b, after_b) for every edge of the grid.
template <class F>
void for_each_edge(const std::vector<double>& v, std::size_t nx, std::size_t ny, F f) {
  auto at = [&](long long iy, long long ix) {
    return iy < 0 || ix < 0 || iy >= static_cast<long long>(ny) || ix >= static_cast<long long>(nx)
               ? NAN
               : v[static_cast<std::size_t>(iy) * nx + static_cast<std::size_t>(ix)];
  };
  for (long long iy = 0; iy < static_cast<long long>(ny); ++iy)
    for (long long ix = 0; ix < static_cast<long long>(nx); ++ix) {
      const std::size_t y = static_cast<std::size_t>(iy), x = static_cast<std::size_t>(ix);
      if (x + 1 < nx) f(GridEdge{y, x, false}, at(iy, ix - 1), at(iy, ix), at(iy, ix + 1), at(iy, ix + 2));
      if (y + 1 < ny) f(GridEdge{y, x, true}, at(iy - 1, ix), at(iy, ix), at(iy + 1, ix), at(iy + 2, ix));
    }
}

}  // namespace

long long strongest_straddle(const std::vector<double>& p, const JumpCriteria& c) {
  long long best = -1;
  double best_jump = 0;
  for (std::size_t i = 1; i + 2 < p.size(); ++i)
    if (straddles(p[i - 1], p[i], p[i + 1], p[i + 2], c)) {
      const double jump = std::fabs(std::fabs(p[i + 1]) - std::fabs(p[i]));
      if (best < 0 || jump > best_jump) best = static_cast<long long>(i), best_jump = jump;
    }
  return best;
}

bool jumps(double a, double b, const JumpCriteria& c) { return std::fabs(std::fabs(a) - std::fabs(b)) > c.jump; }

std::vector<EdgeCells> jump_edges(const std::vector<double>& v, std::size_t nx, std::size_t ny, const JumpCriteria& c) {
  std::vector<EdgeCells> out;
  for_each_edge(v, nx, ny, [&](GridEdge e, double before_a, double a, double b, double after_b) {
    if (jumps(a, b, c)) out.push_back({e, before_a, a, b, after_b});
  });
  return out;
}

std::vector<EdgeCrossing> map_crossings(const std::vector<double>& v, std::size_t nx, std::size_t ny, const JumpCriteria& c) {
  std::vector<EdgeCrossing> out;
  for_each_edge(v, nx, ny, [&](GridEdge e, double before_a, double a, double b, double after_b) {
    if (strongest_straddle({before_a, a, b, after_b}, c) >= 0) out.push_back({e, 0.5});
  });
  return out;
}

std::vector<CrossingChain> chain_crossings(const std::vector<EdgeCrossing>& crossings, std::size_t nx, std::size_t ny) {
  EdgeGraph g{nx, ny, std::vector<char>(2 * nx * ny, 0), std::vector<double>(2 * nx * ny, 0.5),
              std::vector<std::array<long long, 2>>(2 * nx * ny, {-1, -1})};
  for (const EdgeCrossing& c : crossings) {
    const std::size_t e = static_cast<std::size_t>(g.id(c.edge));
    g.marked[e] = 1;
    g.offset[e] = c.offset;
  }
  // Each 2 x 2 block links its marked edges in pairs: bottom, right, top, left around it.
  for (std::size_t iy = 0; iy + 1 < ny; ++iy)
    for (std::size_t ix = 0; ix + 1 < nx; ++ix) {
      const std::array<long long, 4> around = {g.horizontal(iy, ix), g.vertical(iy, ix + 1), g.horizontal(iy + 1, ix),
                                               g.vertical(iy, ix)};
      std::array<long long, 4> m{};
      int n = 0;
      for (long long e : around)
        if (g.marked[static_cast<std::size_t>(e)]) m[static_cast<std::size_t>(n++)] = e;
      if (n == 2) g.link(m[0], m[1]);
      if (n == 3) g.link(m[0], m[1]);  // the third ends here
      if (n == 4) {  // a saddle: two lines pass, each turning through one corner
        g.link(m[0], m[1]);
        g.link(m[2], m[3]);
      }
    }
  // Walk the paths from their ends, then the closed loops that are left.
  std::vector<char> used(g.marked.size(), 0);
  std::vector<CrossingChain> chains;
  auto walk = [&](long long start) {
    CrossingChain chain;
    long long previous = -1, at = start;
    while (at >= 0 && !used[static_cast<std::size_t>(at)]) {
      used[static_cast<std::size_t>(at)] = 1;
      chain.crossings.push_back({g.edge(at), g.offset[static_cast<std::size_t>(at)]});
      const auto& l = g.links[static_cast<std::size_t>(at)];
      const long long next = l[0] != previous && l[0] >= 0 && !used[static_cast<std::size_t>(l[0])] ? l[0] : l[1];
      previous = at;
      at = next >= 0 && !used[static_cast<std::size_t>(next)] ? next : -1;
    }
    chain.closed = chain.crossings.size() > 2 && g.links[static_cast<std::size_t>(start)][1] >= 0;
    chains.push_back(std::move(chain));
  };
  for (std::size_t e = 0; e < g.marked.size(); ++e)
    if (g.marked[e] && !used[e] && g.links[e][1] < 0) walk(static_cast<long long>(e));
  for (std::size_t e = 0; e < g.marked.size(); ++e)
    if (g.marked[e] && !used[e]) walk(static_cast<long long>(e));
  return chains;
}

GridPoint crossing_point(const EdgeCrossing& c) {
  const double x = static_cast<double>(c.edge.ix), y = static_cast<double>(c.edge.iy);
  return c.edge.vertical ? GridPoint{x, y + c.offset} : GridPoint{x + c.offset, y};
}

std::vector<Polyline> link_crossings(const std::vector<EdgeCrossing>& crossings, std::size_t nx, std::size_t ny,
                                     std::size_t min_points) {
  std::vector<Polyline> lines;
  for (const CrossingChain& c : chain_crossings(crossings, nx, ny)) {
    Polyline line;
    for (const EdgeCrossing& e : c.crossings) line.push_back(crossing_point(e));
    if (c.closed) line.push_back(line.front());
    if (line.size() >= min_points) lines.push_back(std::move(line));
  }
  return lines;
}

std::vector<Polyline> extract_jump_lines(const std::vector<double>& v, std::size_t nx, std::size_t ny, const JumpCriteria& c) {
  return link_crossings(map_crossings(v, nx, ny, c), nx, ny, c.min_points);
}

}  // namespace odeatlas

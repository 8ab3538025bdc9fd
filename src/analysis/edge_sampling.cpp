// Bisection of the map's jump edges (see edge_sampling.hpp).
#include "src/analysis/edge_sampling.hpp"

#include <spdlog/spdlog.h>

#include <cmath>

namespace odeatlas {

namespace {

/// The samples along one edge in order: t from cell (iy, ix) (0) to its neighbour (1), with the
/// map's cells beyond them at t = -1 and 2 as context.
struct EdgeProfile {
  GridEdge edge;
  std::vector<double> t, v;
};

}  // namespace

SampledCrossings sample_crossings(const FieldGrid& grid, const JumpCriteria& c, const EdgeSamplingSettings& s,
                                  const PointSampler& sample) {
  SampledCrossings out;
  std::vector<EdgeProfile> profiles;
  for (const EdgeCells& e : jump_edges(grid.values, grid.x.size, grid.y.size, c))
    profiles.push_back({e.edge, {-1, 0, 1, 2}, {e.before_a, e.a, e.b, e.after_b}});
  out.edges = profiles.size();
  for (int level = 1; level <= s.depth; ++level) {
    // The midpoints of the intervals that still jump, every edge's in one batch.
    std::vector<double> xs, ys;
    std::vector<std::size_t> owner;
    for (std::size_t p = 0; p < profiles.size(); ++p) {
      const EdgeProfile& f = profiles[p];
      for (std::size_t i = 1; i + 2 < f.t.size(); ++i)
        if (jumps(f.v[i], f.v[i + 1], c)) {
          const double t = 0.5 * (f.t[i] + f.t[i + 1]);
          xs.push_back(grid.x.coordinate(static_cast<double>(f.edge.ix) + (f.edge.vertical ? 0 : t)));
          ys.push_back(grid.y.coordinate(static_cast<double>(f.edge.iy) + (f.edge.vertical ? t : 0)));
          owner.push_back(p);
        }
    }
    if (xs.empty()) break;
    if (out.problems + static_cast<long long>(xs.size()) > s.budget) {
      spdlog::warn("line sampling stops after {} of {} levels: level {} needs {} problems, past the budget of {}", level - 1, s.depth,
                   level, xs.size(), s.budget);
      break;
    }
    const std::vector<double> values = sample(xs, ys);
    out.problems += static_cast<long long>(xs.size());
    out.depth = level;
    // Insert each edge's new samples after the interval they split (owner is in profile order,
    // and within a profile in interval order).
    std::size_t k = 0;
    for (std::size_t p = 0; p < profiles.size() && k < owner.size(); ++p) {
      if (owner[k] != p) continue;
      EdgeProfile& f = profiles[p];
      EdgeProfile next{f.edge, {f.t[0]}, {f.v[0]}};
      for (std::size_t i = 1; i < f.t.size(); ++i) {
        next.t.push_back(f.t[i]);
        next.v.push_back(f.v[i]);
        if (i + 2 < f.t.size() && jumps(f.v[i], f.v[i + 1], c)) {
          next.t.push_back(0.5 * (f.t[i] + f.t[i + 1]));
          next.v.push_back(values[k++]);
        }
      }
      f = std::move(next);
    }
    spdlog::debug("line sampling level {}: {} problems", level, xs.size());
  }
  for (const EdgeProfile& f : profiles) {
    const long long i = strongest_straddle(f.v, c);
    const bool on_map = strongest_straddle({f.v.front(), f.v[1], f.v[f.v.size() - 2], f.v.back()}, c) >= 0;
    if (i >= 0) {
      const std::size_t u = static_cast<std::size_t>(i);
      out.crossings.push_back({f.edge, 0.5 * (f.t[u] + f.t[u + 1])});
      if (!on_map) ++out.hidden;
    } else if (on_map) {
      ++out.dismissed;
    }
  }
  return out;
}

}  // namespace odeatlas

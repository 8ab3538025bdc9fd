// How the work of a scan spread over its ranks: tiles, problems and tile compute time per
// rank, and how even that was (the multi-GPU issue's load balance). Filled from a scan's own
// tallies at its end, or from an atlas's run log by `odeatlas status`.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "src/atlas/run_log.hpp"

namespace odeatlas {

struct RankLoad {
  int rank = 0;
  long long tiles = 0, problems = 0;
  double compute_seconds = 0;  ///< tile compute time, summed over the rank's workers
};

/// The load of every rank that appears in `timings`, in rank order; `tile_problems(tile)` gives
/// a tile's problem count.
template <class TileProblems>
std::vector<RankLoad> rank_loads(const std::map<long long, TileTiming>& timings, TileProblems tile_problems) {
  std::map<int, RankLoad> by_rank;
  for (const auto& [tile, t] : timings) {
    RankLoad& l = by_rank[t.rank];
    l.rank = t.rank;
    ++l.tiles;
    l.problems += tile_problems(tile);
    l.compute_seconds += t.seconds;
  }
  std::vector<RankLoad> out;
  for (const auto& [rank, l] : by_rank) out.push_back(l);
  return out;
}

/// One line: compute time per rank (min, mean, max) and the balance mean / max (1: even).
std::string load_summary(const std::vector<RankLoad>& loads);

/// A table, a line per rank: tiles, problems, compute seconds, share of all compute.
std::string load_table(const std::vector<RankLoad>& loads);

}  // namespace odeatlas

// How the work of a scan spread over its ranks: tiles, problems and tile compute time per
// rank, and how even that was (the multi-GPU issue's load balance). Filled from a scan's own
// tallies at its end, or from an atlas's run log by `odeatlas status`.
#pragma once

#include <string>
#include <vector>

namespace odeatlas {

struct RankLoad {
  int rank = 0;
  long long tiles = 0, problems = 0;
  double compute_seconds = 0;  ///< tile compute time, summed over the rank's workers
};

/// One line: compute time per rank (min, mean, max) and the balance mean / max (1: even).
std::string load_summary(const std::vector<RankLoad>& loads);

/// A table, a line per rank: tiles, problems, compute seconds, share of all compute (no
/// newline after the last line).
std::string load_table(const std::vector<RankLoad>& loads);

}  // namespace odeatlas

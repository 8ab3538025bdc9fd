// Load balance over ranks, as text.
#include "src/atlas/rank_load.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace odeatlas {

namespace {
double total_seconds(const std::vector<RankLoad>& loads) {
  double total = 0;
  for (const RankLoad& l : loads) total += l.compute_seconds;
  return total;
}
}  // namespace

std::string load_summary(const std::vector<RankLoad>& loads) {
  if (loads.empty()) return "no rank computed a tile";
  double lo = loads.front().compute_seconds, hi = lo;
  for (const RankLoad& l : loads) {
    lo = std::min(lo, l.compute_seconds);
    hi = std::max(hi, l.compute_seconds);
  }
  const double mean = total_seconds(loads) / static_cast<double>(loads.size());
  return fmt::format("{} rank(s), tile compute per rank min {:.3g} s, mean {:.3g} s, max {:.3g} s (balance {:.3f} = mean/max)",
                     loads.size(), lo, mean, hi, hi > 0 ? mean / hi : 1.0);
}

std::string load_table(const std::vector<RankLoad>& loads) {
  const double total = total_seconds(loads);
  std::string out = fmt::format("{:>6} {:>7} {:>11} {:>11} {:>7}", "rank", "tiles", "problems", "compute_s", "share");
  for (const RankLoad& l : loads)
    out += fmt::format("\n{:>6} {:>7} {:>11} {:>11.4g} {:>6.1f}%", l.rank, l.tiles, l.problems, l.compute_seconds,
                       total > 0 ? 100.0 * l.compute_seconds / total : 0.0);
  return out;
}

}  // namespace odeatlas

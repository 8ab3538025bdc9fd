// An adaptive scan's levels (see refinement_levels.hpp).
#include "src/refine/refinement_levels.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace odeatlas::refine {

Levels::Levels(long long na, long long nb, int factor) : na_(na), nb_(nb), factor_(factor) {
  if (na < 2 || nb < 2) throw std::invalid_argument("a refined plane needs at least 2 points along each axis");
  if (factor < 2) throw std::invalid_argument("the refinement factor must be at least 2");
  marked_.emplace_back();
}

long long Levels::size_a(int level) const {
  long long n = na_ - 1;
  for (int k = 0; k < level; ++k) n *= factor_;
  return n + 1;
}

long long Levels::size_b(int level) const {
  long long n = nb_ - 1;
  for (int k = 0; k < level; ++k) n *= factor_;
  return n + 1;
}

long long Levels::point_count(int level) const {
  if (level == 0) return na_ * nb_;
  return static_cast<long long>(points_.at(static_cast<std::size_t>(level - 1)).size());
}

LatticeIndex Levels::point(int level, long long k) const {
  if (level == 0) return {k / nb_, k % nb_};
  return points_.at(static_cast<std::size_t>(level - 1)).at(static_cast<std::size_t>(k));
}

std::optional<PointAt> Levels::find(int level, LatticeIndex p) const {
  if (level < 0 || level >= count() || p.i < 0 || p.j < 0 || p.i >= size_a(level) || p.j >= size_b(level)) return std::nullopt;
  // Down to the coarsest lattice the point lies on.
  while (level > 0 && p.i % factor_ == 0 && p.j % factor_ == 0) {
    p.i /= factor_;
    p.j /= factor_;
    --level;
  }
  if (level == 0) return PointAt{0, p.i * nb_ + p.j};
  const std::vector<LatticeIndex>& pts = points_[static_cast<std::size_t>(level - 1)];
  const auto it = std::lower_bound(pts.begin(), pts.end(), p);
  if (it == pts.end() || !(*it == p)) return std::nullopt;
  return PointAt{level, static_cast<long long>(it - pts.begin())};
}

std::vector<LatticeIndex> Levels::cells(int level) const {
  std::vector<LatticeIndex> out;
  if (level == 0) {
    out.reserve(static_cast<std::size_t>((na_ - 1) * (nb_ - 1)));
    for (long long i = 0; i + 1 < na_; ++i)
      for (long long j = 0; j + 1 < nb_; ++j) out.push_back({i, j});
    return out;
  }
  for (const LatticeIndex& m : marked(level - 1))
    for (int a = 0; a < factor_; ++a)
      for (int b = 0; b < factor_; ++b) out.push_back({m.i * factor_ + a, m.j * factor_ + b});
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<LatticeIndex> Levels::new_points(const std::vector<LatticeIndex>& marked) const {
  std::vector<LatticeIndex> out;
  for (const LatticeIndex& m : marked)
    for (int a = 0; a <= factor_; ++a)
      for (int b = 0; b <= factor_; ++b)
        if ((a % factor_) != 0 || (b % factor_) != 0) out.push_back({m.i * factor_ + a, m.j * factor_ + b});
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

long long Levels::new_point_count(const std::vector<LatticeIndex>& marked) const {
  return static_cast<long long>(new_points(marked).size());
}

void Levels::refine(std::vector<LatticeIndex> marked) {
  std::sort(marked.begin(), marked.end());
  marked.erase(std::unique(marked.begin(), marked.end()), marked.end());
  const int last = count() - 1;
  const std::vector<LatticeIndex> existing = cells(last);
  for (const LatticeIndex& m : marked)
    if (!std::binary_search(existing.begin(), existing.end(), m))
      throw std::invalid_argument("a marked cell that is not a cell of the last level");
  points_.push_back(new_points(marked));
  marked_.back() = std::move(marked);
  marked_.emplace_back();
}

bool marks(const MarkRule& rule, const double (&corners)[4]) {
  int nans = 0;
  for (const double v : corners) nans += std::isnan(v) ? 1 : 0;
  if (nans == 4) return false;
  if (nans > 0) return true;
  double low = corners[0], high = corners[0], largest = 0;
  for (const double v : corners) {
    low = std::min(low, v);
    high = std::max(high, v);
    largest = std::max(largest, std::fabs(v));
  }
  switch (rule.kind) {
    case MarkRule::Kind::categorical: return low != high;
    case MarkRule::Kind::absolute: return high - low > rule.threshold;
    case MarkRule::Kind::relative: return high - low > rule.threshold * largest;
  }
  return false;
}

}  // namespace odeatlas::refine

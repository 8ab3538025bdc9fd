// An adaptive scan's levels (see refinement_levels.hpp).
#include "src/refine/refinement_levels.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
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

long long Levels::point_count(int b) const {
  if (b == 0) return na_ * nb_;
  return static_cast<long long>(batch(b).points.size());
}

LatticeIndex Levels::point(int b, long long k) const {
  if (b == 0) return {k / nb_, k % nb_};
  return batch(b).points.at(static_cast<std::size_t>(k));
}

std::optional<PointAt> Levels::find(int level, LatticeIndex p) const {
  if (level < 0 || p.i < 0 || p.j < 0 || p.i >= size_a(level) || p.j >= size_b(level)) return std::nullopt;
  // Down to the coarsest lattice the point lies on.
  while (level > 0 && p.i % factor_ == 0 && p.j % factor_ == 0) {
    p.i /= factor_;
    p.j /= factor_;
    --level;
  }
  if (level == 0) return PointAt{0, p.i * nb_ + p.j};
  if (level > static_cast<int>(points_.size())) return std::nullopt;
  const std::vector<Entry>& pts = points_[static_cast<std::size_t>(level - 1)];
  const auto it = std::lower_bound(pts.begin(), pts.end(), Entry{p, {}});
  if (it == pts.end() || it->p != p) return std::nullopt;
  return it->at;
}

bool Levels::is_cell(int level, LatticeIndex c) const {
  if (level < 0 || c.i < 0 || c.j < 0 || c.i + 1 >= size_a(level) || c.j + 1 >= size_b(level)) return false;
  if (level == 0) return true;
  const std::vector<LatticeIndex>& parents = marked(level - 1);
  return std::binary_search(parents.begin(), parents.end(), LatticeIndex{c.i / factor_, c.j / factor_});
}

std::vector<LatticeIndex> Levels::cells(int level) const {
  std::vector<LatticeIndex> out;
  if (level == 0) {
    out.reserve(static_cast<std::size_t>((na_ - 1) * (nb_ - 1)));
    for (long long i = 0; i + 1 < na_; ++i)
      for (long long j = 0; j + 1 < nb_; ++j) out.push_back({i, j});
    return out;
  }
  return blocks(marked(level - 1));
}

std::vector<LatticeIndex> Levels::blocks(const std::vector<LatticeIndex>& cells) const {
  std::vector<LatticeIndex> out;
  out.reserve(cells.size() * static_cast<std::size_t>(factor_ * factor_));
  for (const LatticeIndex& m : cells)
    for (int a = 0; a < factor_; ++a)
      for (int b = 0; b < factor_; ++b) out.push_back({m.i * factor_ + a, m.j * factor_ + b});
  std::sort(out.begin(), out.end());
  return out;
}

const std::vector<LatticeIndex>& Levels::marked(int level) const {
  static const std::vector<LatticeIndex> none;
  return level >= 0 && level < count() ? marked_[static_cast<std::size_t>(level)] : none;
}

std::vector<LatticeIndex> Levels::new_points(int level, const std::vector<LatticeIndex>& cells) const {
  std::vector<LatticeIndex> out;
  for (const LatticeIndex& m : cells)
    for (int a = 0; a <= factor_; ++a)
      for (int b = 0; b <= factor_; ++b) {
        const LatticeIndex p{m.i * factor_ + a, m.j * factor_ + b};
        // Level `level` - 1's points (both indices multiples of the factor) and points of an
        // earlier batch of this level (on the edges of cells marked before) are computed.
        if ((a % factor_) != 0 || (b % factor_) != 0)
          if (!find(level, p)) out.push_back(p);
      }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

int Levels::add(int level, std::vector<LatticeIndex> cells) {
  if (level < 1 || level > count()) throw std::invalid_argument("a batch of a level whose level before has no cells");
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  const std::vector<LatticeIndex>& before = marked(level - 1);
  for (const LatticeIndex& c : cells) {
    if (!is_cell(level - 1, c)) throw std::invalid_argument("a marked cell that is not a cell of its level");
    if (std::binary_search(before.begin(), before.end(), c)) throw std::invalid_argument("a cell marked twice");
  }
  Batch b{level, cells, new_points(level, cells)};
  const int number = batch_count() + 1;
  if (level == count()) {
    marked_.emplace_back();
    points_.emplace_back();
  }
  std::vector<LatticeIndex>& m = marked_[static_cast<std::size_t>(level - 1)];
  const std::size_t old_marks = m.size();
  m.insert(m.end(), cells.begin(), cells.end());
  std::inplace_merge(m.begin(), m.begin() + static_cast<std::ptrdiff_t>(old_marks), m.end());
  std::vector<Entry>& pts = points_[static_cast<std::size_t>(level - 1)];
  const std::size_t old_points = pts.size();
  pts.reserve(old_points + b.points.size());
  for (std::size_t k = 0; k < b.points.size(); ++k) pts.push_back({b.points[k], {number, static_cast<long long>(k)}});
  std::inplace_merge(pts.begin(), pts.begin() + static_cast<std::ptrdiff_t>(old_points), pts.end());
  batches_.push_back(std::move(b));
  return number;
}

bool marks(const MarkRule& rule, const double* values, std::size_t n) {
  std::size_t nans = 0;
  for (std::size_t k = 0; k < n; ++k) nans += std::isnan(values[k]) ? 1 : 0;
  if (nans == n) return false;
  if (nans > 0) return true;
  double low = values[0], high = values[0], largest = 0;
  for (std::size_t k = 0; k < n; ++k) {
    low = std::min(low, values[k]);
    high = std::max(high, values[k]);
    largest = std::max(largest, std::fabs(values[k]));
  }
  switch (rule.kind) {
    case MarkRule::Kind::categorical: return low != high;
    case MarkRule::Kind::absolute: return high - low > rule.threshold;
    case MarkRule::Kind::relative: return high - low > rule.threshold * largest;
    case MarkRule::Kind::side: return high > rule.threshold && !(low > rule.threshold);
  }
  return false;
}

}  // namespace odeatlas::refine

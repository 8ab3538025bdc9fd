// The problem index space of a job, its tiles, and each problem's parameters and state.
#include "src/scan/scan_space.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

#include "src/model_catalog.hpp"
#include "src/scan/counter_rng.hpp"
#include "src/util/huge_pages.hpp"
#include "src/util/rational.hpp"

namespace odeatlas {

long long Box::size() const {
  long long n = 1;
  for (long long c : count) n *= c;
  return n;
}

double lattice_value(const Axis& axis, std::size_t target, long long index, long long scale) {
  const std::vector<double>& v = axis.values[target];
  const long long i0 = index / scale, r = index % scale;
  if (r == 0) return v[static_cast<std::size_t>(i0)];
  if (axis.spacing == Axis::Spacing::linear)  // as a linspace of the level's lattice writes it (job_parser.cpp, spaced)
    return v.front() + (v.back() - v.front()) * static_cast<double>(index) / static_cast<double>((axis.size() - 1) * scale);
  const double w = static_cast<double>(r) / static_cast<double>(scale);
  const double a = v[static_cast<std::size_t>(i0)], b = v[static_cast<std::size_t>(i0 + 1)];
  if (axis.spacing == Axis::Spacing::logarithmic && a > 0 && b > 0) return std::exp(std::log(a) + (std::log(b) - std::log(a)) * w);
  return a + (b - a) * w;
}

ScanSpace::ScanSpace(const Job& job, std::optional<LevelPlane> plane) : job_(job), plane_(std::move(plane)) {
  for (std::size_t a = 0; a < job.axes.size(); ++a) {
    if (plane_ && (static_cast<int>(a) == plane_->axis_a || static_cast<int>(a) == plane_->axis_b)) continue;
    dims_.push_back(job.axes[a].size());
    dim_names_.push_back(job.axes[a].label);
  }
  if (plane_) {
    dims_.push_back(static_cast<long long>(plane_->points.size()));
    dim_names_.push_back("point");
  }
  if (job.ensemble.present) {
    dims_.push_back(job.ensemble.count);
    dim_names_.push_back("member");
  }
  if (dims_.empty()) {
    dims_.push_back(1);
    dim_names_.push_back("problem");
  }
  for (long long d : dims_) problems_ *= d;
  tile_shape_.assign(dims_.size(), 1);
  long long room = job.tile_size;
  for (std::size_t k = dims_.size(); k-- > 0;) {
    tile_shape_[k] = std::min(dims_[k], std::max(1LL, room));
    room = std::max(1LL, room / tile_shape_[k]);
    if (tile_shape_[k] < dims_[k]) room = 1;  // a partial dimension: the outer ones stay 1
  }
  tiles_ = 1;
  for (std::size_t k = 0; k < dims_.size(); ++k) {
    tiles_per_dim_.push_back((dims_[k] + tile_shape_[k] - 1) / tile_shape_[k]);
    tiles_ *= tiles_per_dim_.back();
  }
}

Box ScanSpace::tile_box(long long tile) const {
  Box b;
  b.start.resize(dims_.size());
  b.count.resize(dims_.size());
  for (std::size_t k = dims_.size(); k-- > 0;) {
    const long long i = tile % tiles_per_dim_[k];
    tile /= tiles_per_dim_[k];
    b.start[k] = i * tile_shape_[k];
    b.count[k] = std::min(tile_shape_[k], dims_[k] - b.start[k]);
  }
  return b;
}

std::vector<long long> ScanSpace::tile_problems(long long tile) const {
  const Box b = tile_box(tile);
  const std::size_t nd = dims_.size();
  std::vector<long long> out;
  clear_with_room_in_huge_pages(out, static_cast<std::size_t>(b.size()));
  std::vector<long long> idx(nd, 0);
  for (long long n = 0; n < b.size(); ++n) {
    long long flat = 0;
    for (std::size_t k = 0; k < nd; ++k) flat = flat * dims_[k] + b.start[k] + idx[k];
    out.push_back(flat);
    for (std::size_t k = nd; k-- > 0;) {
      if (++idx[k] < b.count[k]) break;
      idx[k] = 0;
    }
  }
  return out;
}

double ScanSpace::section_period_sum() const {
  if (!job_.global_section) return static_cast<double>(problems_);
  constexpr long long chunk = 1 << 16;
  const long long chunks = (problems_ + chunk - 1) / chunk;
  double sum = 0;
  std::exception_ptr error;  // fill's InputError, carried out of the parallel loop
#pragma omp parallel reduction(+ : sum)
  {
    std::vector<long long> problems;
    BatchRequest batch;
#pragma omp for schedule(dynamic)
    for (long long c = 0; c < chunks; ++c) {
      try {
        problems.resize(static_cast<std::size_t>(std::min(chunk, problems_ - c * chunk)));
        for (std::size_t i = 0; i < problems.size(); ++i) problems[i] = c * chunk + static_cast<long long>(i);
        fill(problems, batch);
        for (double period : batch.section_periods) sum += period;
      } catch (...) {
#pragma omp critical(section_period_sum_error)
        if (!error) error = std::current_exception();
      }
    }
  }
  if (error) std::rethrow_exception(error);
  return sum;
}

void ScanSpace::fill(const std::vector<long long>& problems, BatchRequest& batch) const {
  const std::size_t n = problems.size(), np = job_.parameters.size(), nc = job_.initial_state.size();
  batch.count = static_cast<long long>(n);
  // Column by column: each starts as the job's value, then the axes and the ensemble overwrite
  // theirs (sequential writes, nothing copied per problem: a third of the instructions of a
  // problem-by-problem fill, docs/performance.md).
  clear_with_room_in_huge_pages(batch.params, np * n);
  clear_with_room_in_huge_pages(batch.y0, nc * n);
  for (double value : job_.parameters) batch.params.insert(batch.params.end(), n, value);
  for (double value : job_.initial_state) batch.y0.insert(batch.y0.end(), n, value);
  // Problem p is grid point p / members (row-major over the axes, the last fastest; a refined
  // level's point innermost of them), member p % members.
  const long long members = job_.ensemble.present ? job_.ensemble.count : 1;
  const long long points = plane_ ? static_cast<long long>(plane_->points.size()) : 1;
  const auto refined = [&](std::size_t a) { return plane_ && (static_cast<int>(a) == plane_->axis_a || static_cast<int>(a) == plane_->axis_b); };
  long long stride = members * points;
  for (std::size_t a = 0; a < job_.axes.size(); ++a) {
    if (!refined(a)) continue;
    const Axis& axis = job_.axes[a];
    const bool first = static_cast<int>(a) == plane_->axis_a;
    for (std::size_t t = 0; t < axis.targets.size(); ++t) {
      const AxisTarget& target = axis.targets[t];
      double* column = (target.kind == AxisTarget::parameter ? batch.params : batch.y0).data() +
                       static_cast<std::size_t>(target.index) * n;
      for (std::size_t i = 0; i < n; ++i) {
        const refine::LatticeIndex& q = plane_->points[static_cast<std::size_t>((problems[i] / members) % points)];
        column[i] = lattice_value(axis, t, first ? q.i : q.j, plane_->scale);
      }
    }
  }
  for (std::size_t a = job_.axes.size(); a-- > 0;) {
    if (refined(a)) continue;
    const Axis& axis = job_.axes[a];
    const long long size = axis.size();
    for (std::size_t t = 0; t < axis.targets.size(); ++t) {
      const AxisTarget& target = axis.targets[t];
      double* column = (target.kind == AxisTarget::parameter ? batch.params : batch.y0).data() +
                       static_cast<std::size_t>(target.index) * n;
      const double* values = axis.values[t].data();
      for (std::size_t i = 0; i < n; ++i) column[i] = values[(problems[i] / stride) % size];
    }
    stride *= size;
  }
  // The generator's counter: level 0's problem index; on a refined level the problem's index
  // in the whole lattice of the level (the other axes, the two refined ones, the member), with
  // the seed made the level's own: keyed by the point, not by which points were refined.
  std::vector<std::uint64_t> counters;
  std::uint64_t seed = job_.ensemble.seed;
  if (!job_.ensemble.ranges.empty()) {
    counters.resize(n);
    if (!plane_) {
      for (std::size_t i = 0; i < n; ++i) counters[i] = static_cast<std::uint64_t>(problems[i]);
    } else {
      seed ^= 0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(plane_->level);
      const auto lattice = [&](int a) {
        return (job_.axes[static_cast<std::size_t>(a)].size() - 1) * plane_->scale + 1;
      };
      const std::uint64_t na = static_cast<std::uint64_t>(lattice(plane_->axis_a)), nb = static_cast<std::uint64_t>(lattice(plane_->axis_b));
      for (std::size_t i = 0; i < n; ++i) {
        const long long p = problems[i], member = p % members, point = (p / members) % points, other = p / (members * points);
        const refine::LatticeIndex& q = plane_->points[static_cast<std::size_t>(point)];
        counters[i] = ((static_cast<std::uint64_t>(other) * na + static_cast<std::uint64_t>(q.i)) * nb + static_cast<std::uint64_t>(q.j)) *
                          static_cast<std::uint64_t>(members) + static_cast<std::uint64_t>(member);
      }
    }
  }
  for (const Ensemble::Range& r : job_.ensemble.ranges) {
    double* column = batch.y0.data() + static_cast<std::size_t>(r.component) * n;
    for (std::size_t i = 0; i < n; ++i)
      column[i] = r.low + (r.high - r.low) * counter_uniform(seed, counters[i], static_cast<std::uint64_t>(r.component));
  }
  const ModelInfo* model = job_.global_section ? &find_model(job_.model) : nullptr;
  batch.section_periods.assign(model ? n : 0, 0.0);
  if (model) {
    std::vector<double> p(np);  // one problem's parameters, as the model reads them
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < np; ++k) p[k] = batch.params[k * n + i];
      batch.section_periods[i] = global_period(model->second_period(p.data()), "the forcing period ratio");
    }
  }
}

}  // namespace odeatlas

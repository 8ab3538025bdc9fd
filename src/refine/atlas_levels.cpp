// The refined levels of an atlas (see atlas_levels.hpp).
#include "src/refine/atlas_levels.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>

#include "src/atlas/atlas.hpp"
#include "src/atlas/h5.hpp"
#include "src/refine/refinement_marks.hpp"

namespace odeatlas::refine {
namespace {

long long scale_of(int factor, int level) {
  long long s = 1;
  for (int k = 0; k < level; ++k) s *= factor;
  return s;
}

/// The problems of the axes other than the refined ones (a slice's outer part).
long long other_count(const Job& job) {
  long long n = 1;
  for (std::size_t a = 0; a < job.axes.size(); ++a)
    if (static_cast<int>(a) != job.refine.axis_a && static_cast<int>(a) != job.refine.axis_b) n *= job.axes[a].size();
  return n;
}

}  // namespace

int stored_batches(hid_t file) {
  int n = 0;
  while (H5Lexists(file, "levels", H5P_DEFAULT) > 0 && H5Lexists(file, level_group(n + 1).c_str(), H5P_DEFAULT) > 0) ++n;
  return n;
}

StoredRefinement stored_refinement(hid_t file) {
  StoredRefinement s;
  if (H5Lexists(file, "levels", H5P_DEFAULT) <= 0) return s;
  h5::Handle levels(H5Gopen2(file, "levels", H5P_DEFAULT), "open /levels");
  s.factor = static_cast<int>(h5::read_long_attribute(levels, "factor"));
  s.rules = h5::read_string_attribute(levels, "refine_rules");
  s.axes = h5::read_string_list_attribute(levels, "refined_axes");
  return s;
}

int stored_level(hid_t file, int batch) {
  const std::string g = level_group(batch);
  h5::Handle group(H5Gopen2(file, g.c_str(), H5P_DEFAULT), "open " + g);
  const long long level = h5::read_long_attribute(group, "level");
  if (level < 1 || level > 30) throw std::runtime_error(fmt::format("{}: level {} is not a refined level (1 .. 30)", g, level));
  return static_cast<int>(level);
}

LevelPlane stored_plane(hid_t file, const Job& job, int batch) {
  const StoredRefinement s = stored_refinement(file);
  LevelPlane p;
  p.batch = batch;
  p.level = stored_level(file, batch);
  p.axis_a = job.refine.axis_a;
  p.axis_b = job.refine.axis_b;
  for (std::size_t a = 0; a < job.axes.size(); ++a) {
    if (s.axes.size() == 2 && job.axes[a].label == s.axes[0]) p.axis_a = static_cast<int>(a);
    if (s.axes.size() == 2 && job.axes[a].label == s.axes[1]) p.axis_b = static_cast<int>(a);
  }
  p.scale = scale_of(s.factor, p.level);
  const std::string g = level_group(batch);
  const std::vector<long long> i = h5::read_all<long long>(file, g + "/lattice_i", H5T_NATIVE_LLONG);
  const std::vector<long long> j = h5::read_all<long long>(file, g + "/lattice_j", H5T_NATIVE_LLONG);
  if (i.size() != j.size()) throw std::runtime_error(g + ": lattice_i and lattice_j differ in length");
  for (std::size_t k = 0; k < i.size(); ++k) p.points.push_back({i[k], j[k]});
  return p;
}

std::vector<LatticeIndex> stored_refined_cells(hid_t file, int batch) {
  const std::vector<long long> v = h5::read_all<long long>(file, level_group(batch) + "/refined_cells", H5T_NATIVE_LLONG);
  std::vector<LatticeIndex> cells;
  for (std::size_t k = 0; k + 1 < v.size(); k += 2) cells.push_back({v[k], v[k + 1]});
  return cells;
}

Levels stored_levels(hid_t file, long long na, long long nb, int factor, int batches, int finest_level) {
  Levels levels(na, nb, factor);
  for (int b = 1; b <= batches; ++b) {
    const int level = stored_level(file, b);
    if (level > finest_level) break;
    try {
      levels.add(level, stored_refined_cells(file, b));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(fmt::format("{}: its refined cells do not follow from the batches before it ({})", level_group(b), e.what()));
    }
  }
  return levels;
}

LevelPlane job_plane(const Job& job, int level, int batch, std::vector<LatticeIndex> points) {
  LevelPlane p;
  p.level = level;
  p.batch = batch;
  p.axis_a = job.refine.axis_a;
  p.axis_b = job.refine.axis_b;
  p.scale = scale_of(job.refine.factor, level);
  p.points = std::move(points);
  return p;
}

LevelPlane next_plane(const Job& job, const Levels& levels, const NextBatch& next) {
  return job_plane(job, next.level, levels.batch_count() + 1, levels.new_points(next.level, next.cells));
}

MarkRules mark_rules(const Job& job) {
  MarkRules rules;
  for (const RefineDriver& d : job.refine.drivers) rules.rules.push_back(d.rule);
  rules.slices = other_count(job) * (job.ensemble.present ? job.ensemble.count : 1);
  rules.finest_level = job.refine.levels;
  rules.follow = job.refine.follow;
  return rules;
}

DriverValues::DriverValues(const Job& job)
    : job_(job),
      members_(job.ensemble.present ? job.ensemble.count : 1),
      nb_(job.axes[static_cast<std::size_t>(job.refine.axis_b)].size()),
      stride_(job.axes.size(), 1),
      cache_bytes_(std::size_t{256} << 20),
      block_values_(hsize_t{1} << 20) {
  for (std::size_t a = job.axes.size(); a-- > 1;) stride_[a - 1] = stride_[a] * job.axes[a].size();
  for (const RefineDriver& d : job.refine.drivers) per_grid_point_.push_back(field_spec(d.field).per_grid_point);
  if (const char* v = std::getenv("ODEATLAS_MARKING_CACHE_BYTES"); v && *v) cache_bytes_ = static_cast<std::size_t>(std::atoll(v));
  if (const char* v = std::getenv("ODEATLAS_MARKING_BLOCK_VALUES"); v && std::atoll(v) > 0) block_values_ = static_cast<hsize_t>(std::atoll(v));
}

DriverValues::Source DriverValues::source(hid_t file, const std::string& group, const RefineDriver& d) const {
  Source s;
  s.path = group + "/" + field_name(d.field);
  s.trailing_index = d.trailing_index;
  h5::Handle set(H5Dopen2(file, s.path.c_str(), H5P_DEFAULT), "open " + s.path);
  h5::Handle space(H5Dget_space(set), "dataspace of " + s.path);
  s.dims.resize(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
  H5Sget_simple_extent_dims(space, s.dims.data(), nullptr);
  if (d.trailing_index >= 0) s.dims.pop_back();
  // The outermost dimension whose inner dimensions fit a block is cut into pieces that do.
  const hsize_t limit = block_values_;
  s.split = s.dims.size();
  s.inner = 1;
  while (s.split > 0 && s.inner * s.dims[s.split - 1] <= limit) s.inner *= s.dims[--s.split];
  if (s.split == 0) {  // the whole dataset is one block
    s.whole = true;
    return s;
  }
  --s.split;  // cut this one
  s.piece = std::max<hsize_t>(1, limit / s.inner);
  s.pieces = (s.dims[s.split] + s.piece - 1) / s.piece;
  return s;
}

void DriverValues::read(hid_t file, const Levels& levels, int batch) {
  if (batch != static_cast<int>(sources_.size())) throw std::logic_error("the batches' values are read in turn");
  file_ = file;
  std::vector<Source> batch_sources;
  for (const RefineDriver& d : job_.refine.drivers) batch_sources.push_back(source(file, batch ? level_group(batch) : "", d));
  sources_.push_back(std::move(batch_sources));
  points_.push_back(levels.point_count(batch));
}

const std::vector<double>& DriverValues::block(const Source& s, long long key, long long block_index) const {
  if (key == last_key_) return *last_;
  auto it = blocks_.find(key);
  if (it != blocks_.end()) {
    ages_.splice(ages_.begin(), ages_, it->second.age);
  } else {
    // The block's hyperslab: its piece of the cut dimension, the dimensions before it at the
    // block's indices, the ones after it whole (and the trailing one at the driver's entry).
    std::vector<hsize_t> start(s.dims.size(), 0), count = s.dims;
    hsize_t n = 1;
    if (!s.whole) {
      long long rest = block_index;
      const hsize_t piece = static_cast<hsize_t>(rest % static_cast<long long>(s.pieces));
      rest /= static_cast<long long>(s.pieces);
      start[s.split] = piece * s.piece;
      count[s.split] = std::min(s.piece, s.dims[s.split] - start[s.split]);
      for (std::size_t a = s.split; a-- > 0;) {
        start[a] = static_cast<hsize_t>(rest % static_cast<long long>(s.dims[a]));
        count[a] = 1;
        rest /= static_cast<long long>(s.dims[a]);
      }
    }
    for (hsize_t c : count) n *= c;
    if (s.trailing_index >= 0) {
      start.push_back(static_cast<hsize_t>(s.trailing_index));
      count.push_back(1);
    }
    h5::Handle set(H5Dopen2(file_, s.path.c_str(), H5P_DEFAULT), "open " + s.path);
    h5::Handle space(H5Dget_space(set), "dataspace of " + s.path);
    h5::check(H5Sselect_hyperslab(space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), "select " + s.path);
    Block b;
    b.values.resize(static_cast<std::size_t>(n));
    h5::Handle memory = h5::simple_space({n});
    h5::check(H5Dread(set, H5T_NATIVE_DOUBLE, memory, space, H5P_DEFAULT, b.values.data()), "read " + s.path);
    held_ += b.values.size() * sizeof(double);
    ages_.push_front(key);
    b.age = ages_.begin();
    it = blocks_.emplace(key, std::move(b)).first;
    // The least recently used blocks go while the cache is over its size (never the new one).
    while (held_ > cache_bytes_ && ages_.size() > 1) {
      const auto old = blocks_.find(ages_.back());
      held_ -= old->second.values.size() * sizeof(double);
      blocks_.erase(old);
      ages_.pop_back();
    }
  }
  last_key_ = key;
  last_ = &it->second.values;
  return it->second.values;
}

double DriverValues::operator()(std::size_t rule, const PointAt& at, long long slice) const {
  const RefineSettings& r = job_.refine;
  long long other = slice / members_;
  const long long member = slice % members_;
  const bool with_member = !per_grid_point_[rule] && job_.ensemble.present;
  long long flat;
  if (at.batch == 0) {
    // Level 0's flat index of lattice point (i, j) in the slice (other, member): the job's axes
    // in order, the refined ones at their places.
    flat = (at.index / nb_) * stride_[static_cast<std::size_t>(r.axis_a)] + (at.index % nb_) * stride_[static_cast<std::size_t>(r.axis_b)];
    for (std::size_t a = job_.axes.size(); a-- > 0;) {
      if (static_cast<int>(a) == r.axis_a || static_cast<int>(a) == r.axis_b) continue;
      flat += (other % job_.axes[a].size()) * stride_[a];
      other /= job_.axes[a].size();
    }
  } else {
    flat = other * points_[static_cast<std::size_t>(at.batch)] + at.index;
  }
  if (with_member) flat = flat * members_ + member;
  const Source& s = sources_[static_cast<std::size_t>(at.batch)][rule];
  // The block of the flat index: its index over the dimensions up to the cut one's piece.
  long long block_index = 0, offset = flat;
  if (!s.whole) {
    const long long inner = static_cast<long long>(s.inner), q = flat / inner, along = q % static_cast<long long>(s.dims[s.split]);
    const long long piece = along / static_cast<long long>(s.piece);
    block_index = (q / static_cast<long long>(s.dims[s.split])) * static_cast<long long>(s.pieces) + piece;
    offset = (along - piece * static_cast<long long>(s.piece)) * inner + flat % inner;
  }
  const long long key = static_cast<long long>(static_cast<std::size_t>(at.batch) * r.drivers.size() + rule) << 32 | block_index;
  return block(s, key, block_index)[static_cast<std::size_t>(offset)];
}

}  // namespace odeatlas::refine

// The refined levels of an atlas (see atlas_levels.hpp).
#include "src/refine/atlas_levels.hpp"

#include <fmt/format.h>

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

/// One driving field's values on one level, in the order of its dataset without the trailing
/// dimension: for a field with one (components, events, the collapse pair), only the driver's
/// entry along it is read (a hyperslab), not the whole field.
std::vector<double> driver_values(hid_t file, const std::string& group, const RefineDriver& d) {
  const std::string path = group + "/" + field_name(d.field);
  if (d.trailing_index < 0) return h5::read_all<double>(file, path, H5T_NATIVE_DOUBLE);
  h5::Handle set(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open " + path);
  h5::Handle space(H5Dget_space(set), "dataspace of " + path);
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start.back() = static_cast<hsize_t>(d.trailing_index);
  count.back() = 1;
  h5::check(H5Sselect_hyperslab(space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), "select " + path);
  hsize_t n = 1;
  for (std::size_t k = 0; k + 1 < dims.size(); ++k) n *= dims[k];
  std::vector<double> out(static_cast<std::size_t>(n));
  h5::Handle memory = h5::simple_space({n});
  h5::check(H5Dread(set, H5T_NATIVE_DOUBLE, memory, space, H5P_DEFAULT, out.data()), "read " + path);
  return out;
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
      stride_(job.axes.size(), 1) {
  for (std::size_t a = job.axes.size(); a-- > 1;) stride_[a - 1] = stride_[a] * job.axes[a].size();
  for (const RefineDriver& d : job.refine.drivers) per_grid_point_.push_back(field_spec(d.field).per_grid_point);
}

void DriverValues::read(hid_t file, const Levels& levels, int batch) {
  if (batch != static_cast<int>(values_.size())) throw std::logic_error("the batches' values are read in turn");
  values_.emplace_back();
  for (const RefineDriver& d : job_.refine.drivers) values_.back().push_back(driver_values(file, batch ? level_group(batch) : "", d));
  points_.push_back(levels.point_count(batch));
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
  return values_[static_cast<std::size_t>(at.batch)][rule][static_cast<std::size_t>(flat)];
}

}  // namespace odeatlas::refine

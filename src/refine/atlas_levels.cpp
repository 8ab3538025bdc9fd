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
/// dimension (the driver's entry along it picked out).
std::vector<double> driver_values(hid_t file, const std::string& group, const RefineDriver& d) {
  const std::string path = group + "/" + field_name(d.field);
  std::vector<double> all = h5::read_all<double>(file, path, H5T_NATIVE_DOUBLE);
  if (d.trailing_index < 0) return all;
  h5::Handle set(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open " + path);
  h5::Handle space(H5Dget_space(set), "dataspace of " + path);
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  const std::size_t width = dims.back(), at = static_cast<std::size_t>(d.trailing_index);
  std::vector<double> out(all.size() / width);
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = all[k * width + at];
  return out;
}

}  // namespace

int stored_levels(hid_t file) {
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

LevelPlane stored_plane(hid_t file, const Job& job, int level) {
  const StoredRefinement s = stored_refinement(file);
  LevelPlane p;
  p.level = level;
  p.axis_a = job.refine.axis_a;
  p.axis_b = job.refine.axis_b;
  for (std::size_t a = 0; a < job.axes.size(); ++a) {
    if (s.axes.size() == 2 && job.axes[a].label == s.axes[0]) p.axis_a = static_cast<int>(a);
    if (s.axes.size() == 2 && job.axes[a].label == s.axes[1]) p.axis_b = static_cast<int>(a);
  }
  p.scale = scale_of(s.factor, level);
  const std::string g = level_group(level);
  const std::vector<long long> i = h5::read_all<long long>(file, g + "/lattice_i", H5T_NATIVE_LLONG);
  const std::vector<long long> j = h5::read_all<long long>(file, g + "/lattice_j", H5T_NATIVE_LLONG);
  if (i.size() != j.size()) throw std::runtime_error(g + ": lattice_i and lattice_j differ in length");
  for (std::size_t k = 0; k < i.size(); ++k) p.points.push_back({i[k], j[k]});
  return p;
}

std::vector<LatticeIndex> stored_refined_cells(hid_t file, int level) {
  const std::vector<long long> v = h5::read_all<long long>(file, level_group(level) + "/refined_cells", H5T_NATIVE_LLONG);
  std::vector<LatticeIndex> cells;
  for (std::size_t k = 0; k + 1 < v.size(); k += 2) cells.push_back({v[k], v[k + 1]});
  return cells;
}

Levels stored_levels(hid_t file, const Job& job, int count) {
  Levels levels(job.axes[static_cast<std::size_t>(job.refine.axis_a)].size(), job.axes[static_cast<std::size_t>(job.refine.axis_b)].size(),
                job.refine.factor);
  for (int k = 1; k <= count; ++k) levels.refine(stored_refined_cells(file, k));
  return levels;
}

LevelPlane job_plane(const Job& job, int level, std::vector<LatticeIndex> points) {
  LevelPlane p;
  p.level = level;
  p.axis_a = job.refine.axis_a;
  p.axis_b = job.refine.axis_b;
  p.scale = scale_of(job.refine.factor, level);
  p.points = std::move(points);
  return p;
}

LevelPlane next_plane(const Job& job, const Levels& levels, const std::vector<LatticeIndex>& marked) {
  Levels next = levels;
  next.refine(marked);
  LevelPlane p = job_plane(job, levels.count(), {});
  for (long long k = 0; k < next.point_count(p.level); ++k) p.points.push_back(next.point(p.level, k));
  return p;
}

std::vector<LatticeIndex> marked_cells_of(hid_t file, const Job& job, const Levels& levels) {
  const int last = levels.count() - 1;
  const RefineSettings& r = job.refine;
  const long long members = job.ensemble.present ? job.ensemble.count : 1, others = other_count(job);
  // values[level][driver], each in its level's dataset order.
  std::vector<std::vector<std::vector<double>>> values(static_cast<std::size_t>(last + 1));
  for (int l = 0; l <= last; ++l)
    for (const RefineDriver& d : r.drivers) values[static_cast<std::size_t>(l)].push_back(driver_values(file, l ? level_group(l) : "", d));
  // Level 0's flat index of lattice point (i, j) in the slice (other, member): the job's axes in
  // order, the refined ones at their places.
  // Level 0's flat index of lattice point (i, j) in the slice (other, member): the job's axes in
  // order (their strides computed once), the refined ones at their places.
  std::vector<long long> stride(job.axes.size(), 1);
  for (std::size_t a = job.axes.size(); a-- > 1;) stride[a - 1] = stride[a] * job.axes[a].size();
  const auto level0 = [&](long long i, long long j, long long other, long long member, bool with_member) {
    long long flat = i * stride[static_cast<std::size_t>(r.axis_a)] + j * stride[static_cast<std::size_t>(r.axis_b)];
    for (std::size_t a = job.axes.size(); a-- > 0;) {
      if (static_cast<int>(a) == r.axis_a || static_cast<int>(a) == r.axis_b) continue;
      flat += (other % job.axes[a].size()) * stride[a];
      other /= job.axes[a].size();
    }
    return with_member ? flat * members + member : flat;
  };
  std::vector<MarkRule> rules;
  std::vector<bool> per_grid_point;
  for (const RefineDriver& d : r.drivers) {
    rules.push_back(d.rule);
    per_grid_point.push_back(field_spec(d.field).per_grid_point);
  }
  const long long nb = job.axes[static_cast<std::size_t>(r.axis_b)].size();
  return marked_cells(levels, last, rules, others * members, [&](std::size_t rule, const PointAt& at, long long slice) {
    const long long other = slice / members, member = slice % members;
    const bool with_member = !per_grid_point[rule] && job.ensemble.present;
    long long flat;
    if (at.level == 0) {
      flat = level0(at.index / nb, at.index % nb, other, member, with_member);
    } else {
      const long long points = levels.point_count(at.level);
      flat = other * points + at.index;
      if (with_member) flat = flat * members + member;
    }
    return values[static_cast<std::size_t>(at.level)][rule][static_cast<std::size_t>(flat)];
  });
}

}  // namespace odeatlas::refine

// The coordinate variables of an atlas (see atlas_coordinates.hpp).
#include "src/atlas/atlas_coordinates.hpp"

#include <fmt/format.h>
#include <hdf5_hl.h>

#include <algorithm>

#include "kernels/status.hpp"
#include "src/atlas/field_layout.hpp"

namespace odeatlas {
namespace {

std::vector<long long> indices(long long n) {
  std::vector<long long> v(static_cast<std::size_t>(n));
  for (long long i = 0; i < n; ++i) v[static_cast<std::size_t>(i)] = i;
  return v;
}

void describe(hid_t d, const std::string& long_name, const std::string& units = "") {
  h5::write_attribute(d, "long_name", long_name);
  if (!units.empty()) h5::write_attribute(d, "units", units);
}

void make_scale(hid_t d) { h5::check(H5DSset_scale(d, nullptr), "make a dimension scale"); }

/// The coordinate variable of one axis target: its values, units and what it is.
h5::Handle target_coordinate(hid_t file, const AxisTarget& target, const std::vector<double>& values, const ModelInfo& model) {
  h5::Handle d = h5::write_dataset(file, target.name, values);
  if (target.kind == AxisTarget::parameter) {
    const ParameterSpec& p = model.parameters[static_cast<std::size_t>(target.index)];
    describe(d, p.description, p.unit);
    h5::write_attribute(d, "axis_kind", std::string("parameter"));
  } else {
    describe(d, target.name + "(0), the initial value of " + target.name, "state");
    h5::write_attribute(d, "axis_kind", std::string("initial_state"));
  }
  return d;
}

h5::Handle trailing_coordinate(hid_t file, const std::string& dim, const Job& job, const ModelInfo& model) {
  if (dim == "component") {
    std::vector<std::string> names;
    for (int c : job.components) names.push_back("y" + std::to_string(c + 1));
    h5::Handle d = h5::write_dataset(file, dim, names);
    describe(d, "state component");
    return d;
  }
  if (dim == "event") {
    std::vector<std::string> names;
    for (const EventSpec& e : model.events) names.push_back(e.name);
    h5::Handle d = h5::write_dataset(file, dim, names);
    describe(d, "event of the model");
    return d;
  }
  if (dim == "collapse_value") {
    h5::Handle d = h5::write_dataset(file, dim, std::vector<std::string>{"y1_max", "y1_min_after_max"});
    describe(d, "collapse value");
    return d;
  }
  if (dim == "attractor_index") {
    h5::Handle d = h5::write_dataset(file, dim, indices(job.ensemble.count));
    describe(d, "attractor of the grid point (one slot per member)");
    return d;
  }
  // section_time: a fixed period gives sample times; a per-problem global period gives sample
  // numbers (sample k is at t0 + (transient + 1 + k) T of each problem's T).
  std::vector<double> t;
  const int kept = kept_section_points(job), first = job.protocol.transient_periods + job.protocol.recorded_periods - kept;
  for (int k = 0; k < kept; ++k) t.push_back(job.global_section ? double(first + 1 + k) : job.protocol.section_time(first + 1 + k));
  h5::Handle d = h5::write_dataset(file, dim, t);
  if (job.global_section) describe(d, "section point, in global periods since the start", "global periods");
  else describe(d, "time of the section point", "time");
  return d;
}

}  // namespace

namespace {

/// A refined level's `point` dimension: the point's index as its coordinate, and along it the
/// refined axes' values and the point's lattice indices as auxiliary coordinates.
h5::Handle point_coordinates(hid_t file, const Job& job, const ModelInfo& model, const LevelPlane& plane, std::string& auxiliary) {
  const long long n = static_cast<long long>(plane.points.size());
  h5::Handle index = h5::write_dataset(file, "point", indices(n));
  describe(index, "point of the level (its lattice indices: lattice_i, lattice_j)");
  make_scale(index);
  const auto along = [&](h5::Handle d, const std::string& name) {
    h5::check(H5DSattach_scale(d, index, 0), "attach a level's point index");
    auxiliary += (auxiliary.empty() ? "" : " ") + name;
  };
  for (const int a : {plane.axis_a, plane.axis_b}) {
    const Axis& axis = job.axes[static_cast<std::size_t>(a)];
    std::vector<long long> lattice;
    for (const refine::LatticeIndex& q : plane.points) lattice.push_back(a == plane.axis_a ? q.i : q.j);
    for (std::size_t t = 0; t < axis.targets.size(); ++t) {
      std::vector<double> values;
      for (long long i : lattice) values.push_back(lattice_value(axis, t, i, plane.scale));
      along(target_coordinate(file, axis.targets[t], values, model), axis.targets[t].name);
    }
    const std::string name = a == plane.axis_a ? "lattice_i" : "lattice_j";
    h5::Handle d = h5::write_dataset(file, name, lattice);
    describe(d, fmt::format("index along {} on the level's lattice ({} points: {} between neighbouring values of level 0)", axis.label,
                            (axis.size() - 1) * plane.scale + 1, plane.scale));
    along(std::move(d), name);
  }
  return index;
}

}  // namespace

AtlasCoordinates write_coordinates(hid_t file, const Job& job, const ModelInfo& model, const ScanSpace& space,
                                   const std::vector<std::string>& trailing_dims) {
  AtlasCoordinates c;
  for (const std::string& dim : space.dim_names()) {
    if (dim == "point" && space.plane()) {
      c.problem.push_back(point_coordinates(file, job, model, *space.plane(), c.auxiliary));
      continue;
    }
    if (dim == "member") {
      c.problem.push_back(h5::write_dataset(file, "member", indices(job.ensemble.count)));
      describe(c.problem.back(), "ensemble member");
      make_scale(c.problem.back());
      continue;
    }
    if (dim == "problem") {
      c.problem.push_back(h5::write_dataset(file, "problem", indices(1)));
      describe(c.problem.back(), "problem");
      make_scale(c.problem.back());
      continue;
    }
    const Axis& a = *std::find_if(job.axes.begin(), job.axes.end(), [&](const Axis& x) { return x.label == dim; });
    if (a.targets.size() == 1) {
      c.problem.push_back(target_coordinate(file, a.targets[0], a.values[0], model));
      make_scale(c.problem.back());
      continue;
    }
    // A zipped axis: the point's index is the dimension's coordinate; each name is an
    // auxiliary coordinate along it.
    h5::Handle index = h5::write_dataset(file, a.label, indices(a.size()));
    std::string names;
    for (const AxisTarget& t : a.targets) names += (names.empty() ? "" : ", ") + t.name;
    describe(index, "point of the zipped axis (" + names + ")");
    make_scale(index);
    for (std::size_t t = 0; t < a.targets.size(); ++t) {
      h5::Handle aux = target_coordinate(file, a.targets[t], a.values[t], model);
      h5::check(H5DSattach_scale(aux, index, 0), "attach a zipped axis's index");
      c.auxiliary += (c.auxiliary.empty() ? "" : " ") + a.targets[t].name;
    }
    c.problem.push_back(std::move(index));
  }
  if (c.problem.size() != space.dim_names().size()) throw std::logic_error("coordinates: one per problem dimension expected");
  for (const std::string& dim : trailing_dims) {
    if (c.trailing.count(dim)) continue;
    h5::Handle d = trailing_coordinate(file, dim, job, model);
    make_scale(d);
    c.trailing.emplace(dim, std::move(d));
  }
  return c;
}

void attach_coordinates(hid_t field, const AtlasCoordinates& c, std::size_t problem_dims,
                        const std::vector<std::string>& trailing_dims, const std::vector<std::string>& dim_names) {
  for (std::size_t k = 0; k < problem_dims; ++k) {
    h5::check(H5DSset_label(field, static_cast<unsigned>(k), dim_names[k].c_str()), "label a dimension");
    h5::check(H5DSattach_scale(field, c.problem[k], static_cast<unsigned>(k)), "attach a coordinate");
  }
  for (std::size_t t = 0; t < trailing_dims.size(); ++t) {
    const unsigned k = static_cast<unsigned>(problem_dims + t);
    h5::check(H5DSset_label(field, k, trailing_dims[t].c_str()), "label a dimension");
    h5::check(H5DSattach_scale(field, c.trailing.at(trailing_dims[t]), k), "attach a coordinate");
  }
}

ProgressCoordinates write_progress_coordinates(hid_t progress, long long tiles, int status_columns) {
  ProgressCoordinates p;
  p.tile = h5::write_dataset(progress, "tile", indices(tiles));
  describe(p.tile, "tile (docs/atlas.md: a box of whole chunks of every field)");
  make_scale(p.tile);
  std::vector<std::string> names;
  for (int s = 0; s < status_columns; ++s) names.push_back(status_name(static_cast<Status>(s)));
  p.status_code = h5::write_dataset(progress, "status_code", names);
  describe(p.status_code, "how the problems ended (status codes 0 ..)");
  make_scale(p.status_code);
  return p;
}

}  // namespace odeatlas

// Reading a field of an atlas as a 2-D grid (see field_grid.hpp).
#include "src/atlas/field_grid.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "src/atlas/atlas.hpp"
#include "src/atlas/h5.hpp"
#include "src/atlas/level_composite.hpp"
#include "src/fields/field_table.hpp"
#include "src/util/errors.hpp"
#include "src/util/parse.hpp"

namespace odeatlas {

std::string GridAxis::text(std::size_t i) const {
  if (!labels.empty()) return labels[i];
  if (!values.empty()) return fmt::format("{:.4g}", values[i]);
  return std::to_string(i);
}

std::string GridAxis::title() const {
  const std::string shown = initial_state ? name + "(0)" : name;
  return unit.empty() ? shown : shown + " [" + unit + "]";
}

double GridAxis::coordinate(double index) const {
  if (values.size() < 2) return values.empty() ? index : values[0];
  const double clamped = std::clamp(index, 0.0, static_cast<double>(values.size() - 1));
  const std::size_t i = std::min(static_cast<std::size_t>(clamped), values.size() - 2);
  return values[i] + (clamped - static_cast<double>(i)) * (values[i + 1] - values[i]);
}

double GridAxis::index_of(double value) const {
  if (values.size() < 2) return NAN;
  const double sign = values.back() >= values.front() ? 1.0 : -1.0;
  for (std::size_t i = 0; i + 1 < values.size(); ++i)
    if (sign * (values[i + 1] - values[i]) <= 0) return NAN;
  const double span = std::fabs(values.back() - values.front()), slack = 1e-9 * span;
  for (std::size_t i = 0; i + 1 < values.size(); ++i) {
    const double a = values[i], b = values[i + 1];
    if (sign * (value - a) >= -slack && sign * (b - value) >= -slack)
      return static_cast<double>(i) + std::clamp((value - a) / (b - a), 0.0, 1.0);
  }
  return NAN;
}

double GridAxis::half_spacing(double index) const {
  if (values.size() < 2) return 0.5;
  // Within the axis: the cell around the index; at its ends, the nearest whole interval.
  const double last = static_cast<double>(values.size() - 1);
  const double centre = std::clamp(index, 0.5, last - 0.5);
  return 0.5 * std::fabs(coordinate(centre + 0.5) - coordinate(centre - 0.5));
}

namespace {

std::vector<std::string> string_array_attribute(hid_t obj, const char* name) {
  h5::Handle a(H5Aopen(obj, name, H5P_DEFAULT), std::string("attribute ") + name);
  h5::Handle space(H5Aget_space(a), "space");
  std::vector<char*> p(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  h5::Handle t = h5::string_type();
  h5::check(H5Aread(a, t, p.data()), "read attribute");
  std::vector<std::string> out(p.begin(), p.end());
  H5Dvlen_reclaim(t, space, H5P_DEFAULT, p.data());
  return out;
}

/// A dimension's coordinates: its coordinate variable at the root (for a zipped axis, whose
/// coordinate is the point's index, its first name's auxiliary coordinate).
GridAxis describe_dimension(hid_t file, const std::string& group, const std::string& name, hsize_t size) {
  GridAxis d{name, static_cast<std::size_t>(size), {}, {}, "", false};
  std::string coord = group + "/" + name.substr(0, name.find('+'));
  if (!group.empty() && H5Lexists(file, coord.c_str(), H5P_DEFAULT) <= 0) coord = "/" + name.substr(0, name.find('+'));
  if (H5Lexists(file, coord.c_str(), H5P_DEFAULT) <= 0) return d;
  h5::Handle ds(H5Dopen2(file, coord.c_str(), H5P_DEFAULT), "open " + coord);
  h5::Handle type(H5Dget_type(ds), "type");
  if (H5Tget_class(type) == H5T_STRING) {
    h5::Handle space(H5Dget_space(ds), "space");
    std::vector<char*> p(size);
    h5::Handle t = h5::string_type();
    h5::check(H5Dread(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), "read " + coord);
    d.labels.assign(p.begin(), p.end());
    H5Dvlen_reclaim(t, space, H5P_DEFAULT, p.data());
  } else {
    d.values = h5::read_all<double>(file, coord, H5T_NATIVE_DOUBLE);
    if (h5::has_attribute(ds, "units")) d.unit = h5::read_string_attribute(ds, "units");
    d.initial_state = h5::has_attribute(ds, "axis_kind") && h5::read_string_attribute(ds, "axis_kind") == "initial_state";
  }
  return d;
}

/// The index a --select value names along a dimension.
std::size_t select_index(const GridAxis& d, const std::string& value) {
  if (!value.empty() && value[0] == '#') {
    const std::string digits = value.substr(1);
    const long long i = digits == "0" ? 0 : parse_count(digits, "--select " + d.name);
    if (static_cast<std::size_t>(i) >= d.size)
      throw InputError("--select " + d.name + "=" + value + ": index out of range 0.." + std::to_string(d.size - 1));
    return static_cast<std::size_t>(i);
  }
  for (std::size_t i = 0; i < d.labels.size(); ++i)
    if (d.labels[i] == value) return i;
  if (!d.labels.empty()) throw InputError("--select " + d.name + "=" + value + ": not one of its labels");
  const double v = parse_finite(value, "--select " + d.name);
  if (d.values.empty()) throw InputError("--select " + d.name + ": has no coordinates; use " + d.name + "=#INDEX");
  std::size_t best = 0;
  for (std::size_t i = 1; i < d.size; ++i)
    if (std::fabs(d.values[i] - v) < std::fabs(d.values[best] - v)) best = i;
  return best;
}

/// Reads field `name` at the selected indices (dims[k] fixed where fixed[k] >= 0) as doubles,
/// row-major over the remaining dimensions.
std::vector<double> read_selection(hid_t file, const std::string& name, const std::vector<long long>& fixed,
                                   const std::vector<hsize_t>& sizes) {
  h5::Handle ds(H5Dopen2(file, name.c_str(), H5P_DEFAULT), "open " + name);
  h5::Handle fspace(H5Dget_space(ds), "space");
  std::vector<hsize_t> start(sizes.size()), count(sizes.size());
  hsize_t n = 1;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    start[k] = fixed[k] >= 0 ? static_cast<hsize_t>(fixed[k]) : 0;
    count[k] = fixed[k] >= 0 ? 1 : sizes[k];
    n *= count[k];
  }
  h5::check(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), "select");
  h5::Handle mspace = h5::simple_space({n});
  std::vector<double> v(n);
  h5::check(H5Dread(ds, H5T_NATIVE_DOUBLE, mspace, fspace, H5P_DEFAULT, v.data()), "read " + name);
  if (h5::has_attribute(ds, "_FillValue")) {  // what has no value reads as NaN
    h5::Handle a(H5Aopen(ds, "_FillValue", H5P_DEFAULT), "open _FillValue");
    double fill = NAN;
    h5::check(H5Aread(a, H5T_NATIVE_DOUBLE, &fill), "read _FillValue");
    if (!std::isnan(fill))
      for (double& x : v)
        if (x == fill) x = NAN;
  }
  return v;
}

bool is_trailing_dimension(const std::string& n) { return n != "member" && n != "problem" && n != "point" && is_non_axis_dimension(n); }


/// The field of `group` ("" for level 0) with the query's selections, masks and reduction
/// applied, over the dimensions `show` names (empty: the first two free ones of size > 1).
FieldGrid read_reduced(hid_t file, const std::string& group, const FieldQuery& q, const std::vector<std::string>& show) {
  const std::string field = group + "/" + q.field;
  if (!find_field(q.field) || H5Lexists(file, field.c_str(), H5P_DEFAULT) <= 0)
    throw InputError(q.atlas + " has no field '" + q.field + "'" + (group.empty() ? "" : " in " + group));
  h5::Handle ds(H5Dopen2(file, field.c_str(), H5P_DEFAULT), "open " + field);
  const std::vector<std::string> names = string_array_attribute(ds, "dimensions");
  h5::Handle space(H5Dget_space(ds), "space");
  std::vector<hsize_t> sizes(names.size());
  H5Sget_simple_extent_dims(space, sizes.data(), nullptr);
  std::vector<GridAxis> dims;
  for (std::size_t k = 0; k < names.size(); ++k) dims.push_back(describe_dimension(file, group, names[k], sizes[k]));

  // Fixed indices: --select, then defaults for trailing dimensions (first component, last sample).
  std::vector<long long> fixed(dims.size(), -1);
  FieldGrid out;
  for (const std::string& s : q.selects) {
    const auto [dim, value] = split_assignment(s, "--select");
    std::size_t k = 0;
    while (k < dims.size() && dims[k].name != dim) ++k;
    if (k == dims.size())
      throw InputError("--select " + dim + ": field " + q.field + " has no dimension '" + dim + "' (it has: " +
                       fmt::format("{}", fmt::join(names, ", ")) + ")");
    fixed[k] = static_cast<long long>(select_index(dims[k], value));
    out.selection += fmt::format("{}{} = {}", out.selection.empty() ? "" : ", ", dim, dims[k].text(static_cast<std::size_t>(fixed[k])));
  }
  std::vector<std::size_t> shown;
  for (std::size_t k = 0; k < dims.size(); ++k) {
    const std::string& n = dims[k].name;
    if (fixed[k] >= 0) continue;
    if (is_trailing_dimension(n)) fixed[k] = n == "section_time" ? static_cast<long long>(dims[k].size) - 1 : 0;
    else if (show.empty() && n != "member" && dims[k].size > 1 && shown.size() < 2) shown.push_back(k);
    else if (std::find(show.begin(), show.end(), n) != show.end()) shown.push_back(k);
  }
  if (!show.empty() && shown.size() != show.size())
    throw InputError(fmt::format("{}: field {} does not have the dimensions {} free after --select", group, q.field, fmt::join(show, ", ")));
  if (shown.size() < 2 && show.empty())
    throw InputError("field " + q.field + " needs two dimensions of size > 1 left after --select (it has: " +
                     fmt::format("{}", fmt::join(names, ", ")) + ")");
  if (shown.size() == 1) {  // one dimension shown (a level's points): a grid of one row
    dims.push_back(GridAxis{"row", 1, {}, {}, "", false});
    sizes.push_back(1);
    fixed.push_back(-1);
    shown.insert(shown.begin(), dims.size() - 1);
  }
  std::vector<double> v = read_selection(file, field, fixed, std::vector<hsize_t>(sizes.begin(), sizes.begin() + static_cast<long>(names.size())));

  // Problems not computed yet hold every field's fill value (NaN above), the mask fields too.
  // --where FIELD=VALUE masks problems (the mask field's dimensions are a prefix of this one's).
  for (const std::string& w : q.wheres) {
    const auto [mask_name, value] = split_assignment(w, "--where");
    const double want = parse_finite(value, "--where " + mask_name);
    const std::string mask_field = group + "/" + mask_name;
    if (!find_field(mask_name) || H5Lexists(file, mask_field.c_str(), H5P_DEFAULT) <= 0)
      throw InputError("--where: no field '" + mask_name + "'");
    h5::Handle m(H5Dopen2(file, mask_field.c_str(), H5P_DEFAULT), "open " + mask_field);
    h5::Handle ms(H5Dget_space(m), "space");
    const int nm = H5Sget_simple_extent_ndims(ms);
    std::vector<hsize_t> msizes(static_cast<std::size_t>(nm));
    H5Sget_simple_extent_dims(ms, msizes.data(), nullptr);
    for (int k = 0; k < nm; ++k)
      if (static_cast<std::size_t>(k) >= sizes.size() || msizes[static_cast<std::size_t>(k)] != sizes[static_cast<std::size_t>(k)])
        throw InputError("--where " + mask_name + ": its dimensions are not those of " + q.field);
    const std::vector<long long> mfixed(fixed.begin(), fixed.begin() + nm);
    const std::vector<double> mask = read_selection(file, mask_field, mfixed, msizes);
    hsize_t inner = 1;  // elements of v per mask element: the rest of the free dims
    for (std::size_t k = static_cast<std::size_t>(nm); k < dims.size(); ++k)
      if (fixed[k] < 0) inner *= sizes[k];
    for (std::size_t i = 0; i < v.size(); ++i)
      if (mask[i / inner] != want) v[i] = NAN;
    out.selection += fmt::format("{}{} = {}", out.selection.empty() ? "" : ", ", mask_name, value);
  }

  // Reduce every free dimension except the two shown (members: the highest period, as the paper).
  out.y = dims[shown[0]];
  out.x = dims[shown[1]];
  const std::size_t nx = out.x.size;
  out.values.assign(out.y.size * nx, NAN);
  std::vector<long long> seen(out.values.size(), 0);
  std::vector<double> low;  // for "spread": the minimum beside the maximum in values
  if (q.reduce == "spread") low.assign(out.values.size(), NAN);
  std::vector<std::size_t> free_dims;
  for (std::size_t k = 0; k < dims.size(); ++k)
    if (fixed[k] < 0) free_dims.push_back(k);
  std::vector<hsize_t> idx(free_dims.size(), 0);
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::size_t y = 0, x = 0;
    for (std::size_t f = 0; f < free_dims.size(); ++f) {
      if (free_dims[f] == shown[0]) y = idx[f];
      if (free_dims[f] == shown[1]) x = idx[f];
    }
    const double value = q.absolute ? std::fabs(v[i]) : v[i];
    double& g = out.values[y * nx + x];
    if (!std::isnan(value)) {
      long long& c = seen[y * nx + x];
      if (c == 0) g = value;
      else if (q.reduce == "max" || q.reduce == "spread") g = std::max(g, value);
      else if (q.reduce == "min") g = std::min(g, value);
      else if (q.reduce == "mean") g += value;
      if (!low.empty()) low[y * nx + x] = c == 0 ? value : std::min(low[y * nx + x], value);
      ++c;
    }
    for (std::size_t f = free_dims.size(); f-- > 0;) {
      if (++idx[f] < sizes[free_dims[f]]) break;
      idx[f] = 0;
    }
  }
  for (std::size_t i = 0; i < out.values.size(); ++i) {
    if (q.reduce == "mean" && seen[i] > 0) out.values[i] /= static_cast<double>(seen[i]);
    if (!low.empty() && seen[i] > 0) out.values[i] -= low[i];
  }
  return out;
}

}  // namespace

FieldGrid read_field_grid(const FieldQuery& q) {
  setenv("HDF5_USE_FILE_LOCKING", "FALSE", 0);
  const AtlasIdentity id = inspect_atlas(q.atlas);
  if (!id.exists) throw InputError(q.atlas + ": no such file");
  if (!id.is_atlas) throw InputError(id.problem);
  h5::Handle file(H5Fopen(q.atlas.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open " + q.atlas);
  FieldGrid grid = read_reduced(file, "", q, {});
  if (q.finest_level != 0) compose_levels(file, q, grid, [&](int batch) {
    return read_reduced(file, level_group(batch), q, {"point"}).values;
  });
  return grid;
}

}  // namespace odeatlas

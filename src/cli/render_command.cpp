// `odeatlas render`: a field of an atlas over two dimensions, as a labelled PNG.
#include "src/cli/render_command.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdlib>

#include "src/atlas/atlas.hpp"
#include "src/render/image.hpp"
#include "src/render/palette.hpp"
#include "src/util/errors.hpp"
#include "src/util/parse.hpp"

namespace odeatlas {

CLI::App* add_render_command(CLI::App& app, RenderArguments& a) {
  CLI::App* c = app.add_subcommand("render", "draw a field of an atlas over two of its dimensions into a PNG");
  c->add_option("atlas", a.atlas, "atlas file")->required();
  c->add_option("--field", a.field, "dataset to draw (e.g. period, max, event_state)")->required();
  c->add_option("--out", a.out, "PNG file")->required();
  c->add_option("--select", a.selects, "DIM=VALUE (nearest coordinate), DIM=#INDEX or DIM=NAME (repeatable)");
  c->add_option("--where", a.wheres, "FIELD=VALUE: only problems whose FIELD equals VALUE (e.g. period=1)");
  c->add_option("--reduce", a.reduce, "over the dimensions left (ensemble members): max, min, mean, first")
      ->check(CLI::IsMember({"max", "min", "mean", "first"}));
  c->add_option("--palette", a.palette, "auto, period, whitered, viridis");
  c->add_flag("--abs", a.absolute, "colour the absolute value");
  c->add_option("--low", a.low, "value at the bottom of the colour range");
  c->add_option("--high", a.high, "value at the top of the colour range");
  return c;
}

namespace {

/// One dimension of a field: its name, size, coordinate values or labels, and unit.
struct Dimension {
  std::string name;
  hsize_t size = 0;
  std::vector<double> values;
  std::vector<std::string> labels;
  std::string unit;
  std::string text(hsize_t i) const {
    if (!labels.empty()) return labels[i];
    if (!values.empty()) return fmt::format("{:.4g}", values[i]);
    return std::to_string(i);
  }
};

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

Dimension describe_dimension(hid_t file, const std::string& name, hsize_t size) {
  Dimension d{name, size, {}, {}, ""};
  const std::string coord = "/coords/" + name.substr(0, name.find('+'));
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
  }
  return d;
}

/// The index a --select value names along a dimension.
hsize_t select_index(const Dimension& d, const std::string& value) {
  if (!value.empty() && value[0] == '#') {
    const long long i = parse_count(value.substr(1) == "0" ? "1" : value.substr(1), "--select " + d.name) - (value.substr(1) == "0" ? 1 : 0);
    if (static_cast<hsize_t>(i) >= d.size) throw InputError("--select " + d.name + "=" + value + ": index out of range 0.." + std::to_string(d.size - 1));
    return static_cast<hsize_t>(i);
  }
  for (hsize_t i = 0; i < d.labels.size(); ++i)
    if (d.labels[i] == value) return i;
  if (!d.labels.empty()) throw InputError("--select " + d.name + "=" + value + ": not one of its labels");
  const double v = parse_finite(value, "--select " + d.name);
  if (d.values.empty()) throw InputError("--select " + d.name + ": has no coordinates; use " + d.name + "=#INDEX");
  hsize_t best = 0;
  for (hsize_t i = 1; i < d.size; ++i)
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
  return v;
}

}  // namespace

void render_field(const RenderArguments& a) {
  setenv("HDF5_USE_FILE_LOCKING", "FALSE", 0);
  const AtlasIdentity id = inspect_atlas(a.atlas);
  if (!id.exists) throw InputError(a.atlas + ": no such file");
  if (!id.is_atlas) throw InputError(id.problem);
  h5::Handle file(H5Fopen(a.atlas.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open " + a.atlas);
  if (H5Lexists(file, a.field.c_str(), H5P_DEFAULT) <= 0 || a.field == "coords" || a.field == "progress")
    throw InputError(a.atlas + " has no field '" + a.field + "'");
  h5::Handle ds(H5Dopen2(file, a.field.c_str(), H5P_DEFAULT), "open " + a.field);
  const std::vector<std::string> names = string_array_attribute(ds, "dimensions");
  h5::Handle space(H5Dget_space(ds), "space");
  std::vector<hsize_t> sizes(names.size());
  H5Sget_simple_extent_dims(space, sizes.data(), nullptr);
  std::vector<Dimension> dims;
  for (std::size_t k = 0; k < names.size(); ++k) dims.push_back(describe_dimension(file, names[k], sizes[k]));

  // Fixed indices: --select, then defaults for trailing dimensions (first component, last sample).
  std::vector<long long> fixed(dims.size(), -1);
  std::string selected;
  for (const std::string& s : a.selects) {
    const auto [dim, value] = split_assignment(s, "--select");
    std::size_t k = 0;
    while (k < dims.size() && dims[k].name != dim) ++k;
    if (k == dims.size()) throw InputError("--select " + dim + ": field " + a.field + " has no dimension '" + dim + "' (it has: " + fmt::format("{}", fmt::join(names, ", ")) + ")");
    fixed[k] = static_cast<long long>(select_index(dims[k], value));
    selected += fmt::format("{}{} = {}", selected.empty() ? "" : ", ", dim, dims[k].text(static_cast<hsize_t>(fixed[k])));
  }
  std::vector<std::size_t> shown;
  for (std::size_t k = 0; k < dims.size(); ++k) {
    const std::string& n = dims[k].name;
    const bool trailing = n == "component" || n == "section_time" || n == "event" || n == "collapse_value" || n == "attractor_index";
    if (fixed[k] >= 0) continue;
    if (trailing) fixed[k] = n == "section_time" ? static_cast<long long>(dims[k].size) - 1 : 0;
    else if (n != "member" && dims[k].size > 1 && shown.size() < 2) shown.push_back(k);
  }
  if (shown.size() < 2)
    throw InputError("render needs two dimensions of size > 1 left after --select (field " + a.field + " has: " +
                     fmt::format("{}", fmt::join(names, ", ")) + ")");
  std::vector<double> v = read_selection(file, a.field, fixed, sizes);

  // --where FIELD=VALUE masks problems (the mask field's dimensions are a prefix of this one's).
  for (const std::string& w : a.wheres) {
    const auto [field, value] = split_assignment(w, "--where");
    const double want = parse_finite(value, "--where " + field);
    if (H5Lexists(file, field.c_str(), H5P_DEFAULT) <= 0) throw InputError("--where: no field '" + field + "'");
    h5::Handle m(H5Dopen2(file, field.c_str(), H5P_DEFAULT), "open " + field);
    h5::Handle ms(H5Dget_space(m), "space");
    const int nm = H5Sget_simple_extent_ndims(ms);
    std::vector<hsize_t> msizes(static_cast<std::size_t>(nm));
    H5Sget_simple_extent_dims(ms, msizes.data(), nullptr);
    for (int k = 0; k < nm; ++k)
      if (msizes[static_cast<std::size_t>(k)] != sizes[static_cast<std::size_t>(k)])
        throw InputError("--where " + field + ": its dimensions are not those of " + a.field);
    const std::vector<long long> mfixed(fixed.begin(), fixed.begin() + nm);
    const std::vector<double> mask = read_selection(file, field, mfixed, msizes);
    hsize_t inner = 1;  // elements of v per mask element: the rest of the free dims
    for (std::size_t k = static_cast<std::size_t>(nm); k < dims.size(); ++k)
      if (fixed[k] < 0) inner *= sizes[k];
    for (std::size_t i = 0; i < v.size(); ++i)
      if (mask[i / inner] != want) v[i] = NAN;
    selected += fmt::format("{}{} = {}", selected.empty() ? "" : ", ", field, value);
  }

  // Reduce every free dimension except the two shown (members: the highest period, as the paper).
  const std::size_t ny = static_cast<std::size_t>(sizes[shown[0]]), nx = static_cast<std::size_t>(sizes[shown[1]]);
  std::vector<double> grid(ny * nx, NAN);
  std::vector<long long> seen(ny * nx, 0);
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
    const double value = a.absolute ? std::fabs(v[i]) : v[i];
    double& g = grid[y * nx + x];
    if (!std::isnan(value)) {
      long long& c = seen[y * nx + x];
      if (c == 0 || a.reduce == "first") g = c == 0 ? value : g;
      else if (a.reduce == "max") g = std::max(g, value);
      else if (a.reduce == "min") g = std::min(g, value);
      else g += value;
      ++c;
    }
    for (std::size_t f = free_dims.size(); f-- > 0;) {
      if (++idx[f] < sizes[free_dims[f]]) break;
      idx[f] = 0;
    }
  }
  if (a.reduce == "mean")
    for (std::size_t i = 0; i < grid.size(); ++i)
      if (seen[i] > 0) grid[i] /= static_cast<double>(seen[i]);

  const Palette palette = palette_named(a.palette != "auto" ? a.palette
                                        : (a.field == "period" || a.field == "attractor_count") ? "period"
                                        : a.field == "event_state" ? "whitered" : "viridis");
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (double g : grid)
    if (!std::isnan(g)) {
      lo = std::min(lo, g);
      hi = std::max(hi, g);
    }
  if (a.low) lo = *a.low;
  if (a.high) hi = *a.high;
  if (!(lo <= hi)) lo = hi = 0;
  auto colour = [&](double g) {
    return palette == Palette::periods ? period_colour(g) : palette == Palette::white_red ? white_red(g, lo, hi) : viridis(g, lo, hi);
  };

  // Layout: plot area, axes, colour bar or legend.
  const int cell = std::max(1, std::min(600 / static_cast<int>(nx), 600 / static_cast<int>(ny)));
  const int pw = cell * static_cast<int>(nx), ph = cell * static_cast<int>(ny);
  const int left = 90, top = 50, right = 150, bottom = 70;
  Image img(left + pw + right, top + ph + bottom);
  for (std::size_t y = 0; y < ny; ++y)
    for (std::size_t x = 0; x < nx; ++x)
      img.fill(left + static_cast<int>(x) * cell, top + ph - (static_cast<int>(y) + 1) * cell, cell, cell, colour(grid[y * nx + x]));
  img.frame(left - 1, top - 1, pw + 2, ph + 2, {0, 0, 0});
  const Dimension& dy = dims[shown[0]];
  const Dimension& dx = dims[shown[1]];
  bool font = true;
  for (int t = 0; t < 5; ++t) {
    const hsize_t ix = static_cast<hsize_t>(std::lround(t * (nx - 1) / 4.0)), iy = static_cast<hsize_t>(std::lround(t * (ny - 1) / 4.0));
    const int px = left + static_cast<int>(ix) * cell + cell / 2, py = top + ph - static_cast<int>(iy) * cell - cell / 2;
    img.fill(px, top + ph, 1, 6, {0, 0, 0});
    img.fill(left - 6, py, 6, 1, {0, 0, 0});
    font = img.text(px, top + ph + 20, dx.text(ix), 12, 1) && font;
    img.text(left - 9, py + 4, dy.text(iy), 12, 2);
  }
  auto axis_title = [](const Dimension& d) { return d.unit.empty() ? d.name : d.name + " [" + d.unit + "]"; };
  img.text(left + pw / 2, top + ph + 48, axis_title(dx), 15, 1);
  img.text(22, top + ph / 2, axis_title(dy), 15, 1, true);
  img.text(left + pw / 2, 30, a.field + (a.absolute ? " (absolute value)" : "") + (selected.empty() ? "" : "   (" + selected + ")"), 15, 1);
  const int bx = left + pw + 30;
  if (palette == Palette::periods) {
    for (int p = 1; p <= 7; ++p) {
      const int y = top + (p - 1) * 26;
      img.fill(bx, y, 20, 20, period_colour(p == 7 ? 0 : p));
      img.text(bx + 28, y + 15, p == 7 ? "none" : fmt::format("period {}", p), 13);
    }
  } else {
    for (int j = 0; j < ph; ++j) img.fill(bx, top + j, 20, 1, colour(hi - (hi - lo) * j / std::max(1, ph - 1)));
    img.frame(bx - 1, top - 1, 22, ph + 2, {0, 0, 0});
    for (int t = 0; t < 5; ++t) img.text(bx + 28, top + ph - t * (ph - 1) / 4 + 5, fmt::format("{:.3g}", lo + (hi - lo) * t / 4), 12);
  }
  if (!font) spdlog::warn("no font found (install fonts-dejavu-core or set ODEATLAS_FONT): the figure has no labels");
  img.write_png(a.out);
}

}  // namespace odeatlas

// The integrity check of an atlas (see atlas_check.hpp).
#include "src/atlas/atlas_check.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "src/atlas/atlas.hpp"
#include "src/atlas/field_layout.hpp"
#include "src/atlas/h5.hpp"
#include "src/atlas/tile_io.hpp"
#include "src/job/job_parser.hpp"
#include "src/model_catalog.hpp"
#include "src/scan/scan_space.hpp"
#include "src/util/errors.hpp"
#include "src/util/hash.hpp"

namespace odeatlas {
namespace {

std::vector<hsize_t> dataset_shape(hid_t d) {
  h5::Handle space(H5Dget_space(d), "dataspace");
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(0, H5Sget_simple_extent_ndims(space))));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

std::string shape_text(const std::vector<hsize_t>& dims) { return dims.empty() ? "scalar" : fmt::format("{}", fmt::join(dims, " x ")); }

/// The status values of one tile's box.
std::vector<signed char> read_tile_status(hid_t status, const Box& box) {
  std::vector<signed char> v(static_cast<std::size_t>(box.size()));
  read_box(status, box, {}, H5T_NATIVE_SCHAR, v.data());
  return v;
}

/// The damage found, as the first thing wrong; the tiles are judged only when there is none.
std::string check_structure(hid_t file, const std::string& path, Job& job) {
  for (const char* a : {"job_text", "job_hash", "model", "problem_count", "tile_count", "tile_size"})
    if (!h5::has_attribute(file, a)) return fmt::format("the root attribute {} is missing", a);
  const std::string text = h5::read_string_attribute(file, "job_text");
  if (fnv1a_hex(text) != h5::read_string_attribute(file, "job_hash")) return "its job_text does not match its job_hash (edited?)";
  try {
    job = parse_job(text, path + " (its job_text)");
  } catch (const InputError& e) {
    return std::string("its job cannot be read by this build: ") + e.what();
  }
  return "";
}

/// The scan in `group` ("" for level 0) against `job` and `space`: its sizes, fields and
/// progress tables, and each done tile's results.
void check_scan(hid_t file, const std::string& group, const Job& job, const ScanSpace& space, bool read_data, AtlasCheck& c) {
  const std::string where = group.empty() ? std::string("/") : group;
  if (!group.empty() && H5Lexists(file, where.c_str(), H5P_DEFAULT) <= 0) {
    c.damage = "the group " + where + " is missing";
    return;
  }
  h5::Handle scan(H5Oopen(file, where.c_str(), H5P_DEFAULT), "open " + where);
  c.tiles = space.tile_count();
  c.problems = space.problem_count();
  const struct { const char* name; long long expected; } sizes[] = {
      {"problem_count", space.problem_count()}, {"tile_count", space.tile_count()}, {"tile_size", job.tile_size}};
  for (const auto& s : sizes) {
    if (!h5::has_attribute(scan, s.name)) {
      c.damage = fmt::format("the attribute {} of {} is missing", s.name, where);
      return;
    }
    const long long stored = h5::read_long_attribute(scan, s.name);
    if (stored != s.expected) {
      c.damage = fmt::format("its attribute {} is {}, its job makes {}", s.name, stored, s.expected);
      return;
    }
  }
  const ModelInfo& model = find_model(job.model);
  for (const FieldLayout& f : field_layouts(job, model)) {
    const std::string name = group + "/" + field_name(f.field);
    if (H5Lexists(file, name.c_str(), H5P_DEFAULT) <= 0) {
      c.damage = fmt::format("the field dataset {} is missing", name);
      return;
    }
    std::vector<hsize_t> want;
    const std::size_t problem_dims = space.dims().size() - (f.per_grid_point ? 1 : 0);
    for (std::size_t k = 0; k < problem_dims; ++k) want.push_back(static_cast<hsize_t>(space.dims()[k]));
    for (hsize_t t : f.trailing) want.push_back(t);
    h5::Handle d(H5Dopen2(file, name.c_str(), H5P_DEFAULT), "open " + name);
    const std::vector<hsize_t> got = dataset_shape(d);
    if (got != want) {
      c.damage = fmt::format("the field dataset {} is {}, its job makes {}", name, shape_text(got), shape_text(want));
      return;
    }
  }
  const std::vector<hsize_t> want_done{static_cast<hsize_t>(c.tiles)}, want_counts{static_cast<hsize_t>(c.tiles), atlas_status_columns};
  const std::string progress = group + "/progress", done_name = progress + "/tile_done", counts_name = progress + "/tile_status_counts";
  for (const auto& [name, want] : {std::pair{done_name.c_str(), want_done}, std::pair{counts_name.c_str(), want_counts}}) {
    if (H5Lexists(file, progress.c_str(), H5P_DEFAULT) <= 0 || H5Lexists(file, name, H5P_DEFAULT) <= 0) {
      c.damage = fmt::format("the progress table {} is missing", name);
      return;
    }
    h5::Handle d(H5Dopen2(file, name, H5P_DEFAULT), std::string("open ") + name);
    if (dataset_shape(d) != want) {
      c.damage = fmt::format("the progress table {} is {}, its job makes {}", name, shape_text(dataset_shape(d)), shape_text(want));
      return;
    }
  }
  c.complete = h5::read_all<unsigned char>(file, done_name, H5T_NATIVE_UCHAR);
  c.counts = h5::read_all<long long>(file, counts_name, H5T_NATIVE_LLONG);
  h5::Handle status(H5Dopen2(file, (group + "/status").c_str(), H5P_DEFAULT), "open " + group + "/status");
  c.data_read = read_data;
  for (long long t = 0; t < c.tiles; ++t) {
    unsigned char& done = c.complete[static_cast<std::size_t>(t)];
    if (!done) continue;
    ++c.tiles_done;
    const Box box = space.tile_box(t);
    const long long* row = c.counts.data() + static_cast<std::size_t>(t) * atlas_status_columns;
    long long sum = 0;
    for (int s = 0; s < atlas_status_columns; ++s) sum += row[s];
    std::string why;
    if (sum != box.size()) why = fmt::format("tile {} is marked done but its status counts sum to {} of its {} problems", t, sum, box.size());
    if (why.empty() && read_data) {
      long long seen[atlas_status_columns] = {}, missing = 0;
      for (signed char s : read_tile_status(status, box)) {
        if (s >= 0 && s < atlas_status_columns) ++seen[s];
        else ++missing;
      }
      if (missing) why = fmt::format("tile {} is marked done but {} of its problems have no status (-1)", t, missing);
      for (int s = 0; why.empty() && s < atlas_status_columns; ++s)
        if (seen[s] != row[s]) why = fmt::format("tile {} is marked done but its status values disagree with its status counts", t);
    }
    if (!why.empty()) {
      if (c.unfinished_done.empty()) c.first_unfinished = why;
      c.unfinished_done.push_back(t);
      done = 0;
    }
  }

}

}  // namespace

AtlasCheck check_atlas(const std::string& path, bool read_data) {
  h5::quiet_errors();
  AtlasCheck c;
  h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open " + path);
  Job job;
  c.damage = check_structure(file, path, job);
  if (!c.damage.empty()) return c;
  const ScanSpace space(job);
  check_scan(file, "", job, space, read_data, c);
  c.job = std::move(job);
  return c;
}

AtlasCheck check_level(const std::string& path, const Job& job, const ScanSpace& space, bool read_data) {
  h5::quiet_errors();
  AtlasCheck c;
  h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open " + path);
  check_scan(file, level_group(space.plane()->batch), job, space, read_data, c);
  return c;
}

}  // namespace odeatlas

// The atlas: creation, identity, parallel tile writes.
#include "src/atlas/atlas.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <hdf5_hl.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <tuple>

#include "src/atlas/atlas_budget.hpp"
#include "src/atlas/atlas_coordinates.hpp"
#include "src/atlas/atlas_journal.hpp"
#include "src/atlas/cf_attributes.hpp"
#include "src/atlas/field_layout.hpp"
#include "src/atlas/field_values.hpp"
#include "src/atlas/run_log.hpp"
#include "src/atlas/tile_io.hpp"
#include "src/job/resolved_settings.hpp"
#include "src/scan/attractors.hpp"
#include "src/model_catalog.hpp"
#include "src/util/build_info.hpp"
#include "src/util/command_line.hpp"
#include "src/util/disk_space.hpp"
#include "src/util/huge_pages.hpp"

namespace odeatlas {
namespace {

h5::Handle make_progress(hid_t group, const char* name, hid_t type, const std::vector<hsize_t>& dims, const void* fill) {
  h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), "dcpl");
  h5::check(H5Pset_alloc_time(dcpl, H5D_ALLOC_TIME_EARLY), "early allocation");
  // A string's fill value is left to HDF5's default (NULs): the netCDF library reads a
  // fixed-length string's fill value into a buffer the size of a pointer (and corrupts its heap).
  if (fill) h5::check(H5Pset_fill_value(dcpl, type, fill), "fill value");
  h5::Handle space = h5::simple_space(dims);
  return h5::Handle(H5Dcreate2(group, name, type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), std::string("create /progress/") + name);
}

}  // namespace

AtlasIdentity inspect_atlas(const std::string& path) {
  AtlasIdentity id;
  struct stat st;
  if (stat(path.c_str(), &st) != 0) return id;
  id.exists = true;
  if (journal_pending(path)) {  // half changed: reading it could mislead (roll_back restores it)
    id.problem = path + " has a batch addition that did not finish (" + journal_path(path) +
                 "): `odeatlas status " + path + "` or the next `odeatlas run` rolls it back";
    return id;
  }
  h5::quiet_errors();
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    id.problem = path + " exists and is not an HDF5 file";
    return id;
  }
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) {
    id.problem = path + " is an HDF5 file that cannot be opened (damaged?)";
    return id;
  }
  h5::Handle file(f, "open");
  if (!h5::has_attribute(file, "odeatlas_format") || !h5::has_attribute(file, "job_hash")) {
    id.problem = path + " is an HDF5 file but not an odeatlas atlas";
    return id;
  }
  id.format = h5::read_string_attribute(file, "odeatlas_format");
  id.job_hash = h5::read_string_attribute(file, "job_hash");
  if (h5::has_attribute(file, "job_text")) id.job_text = h5::read_string_attribute(file, "job_text");
  if (h5::has_attribute(file, "resolved_settings")) id.resolved_settings = h5::read_string_attribute(file, "resolved_settings");
  if (h5::has_attribute(file, "resolved_problem")) id.resolved_problem = h5::read_string_attribute(file, "resolved_problem");
  if (h5::has_attribute(file, "solver")) id.solver = h5::read_string_attribute(file, "solver");
  if (h5::has_attribute(file, "code_version")) id.code_version = h5::read_string_attribute(file, "code_version");
  if (id.format == atlas_format_1) {
    id.outdated = true;
    id.problem = path + " is an atlas of the first layout (" + atlas_format_1 + ", made before 2026-12-21), which this build "
                 "no longer reads: `odeatlas upgrade " + path + "` converts it in place, its results kept";
  } else if (id.format != atlas_format) {
    id.problem = path + " is an odeatlas atlas of the layout " + id.format + ", which this build (" + build_name(build_description()) +
                 ", layout " + atlas_format + ") does not know: read it with the build that made it (" + build_name(id.code_version) + ") or a newer one";
  } else {
    id.is_atlas = true;
  }
  return id;
}

namespace {

void write_entry(hid_t dset, long long tile, hsize_t width, hid_t mem_type, const void* data) {
  h5::Handle fspace(H5Dget_space(dset), "dataspace");
  const int rank = H5Sget_simple_extent_ndims(fspace);
  hsize_t start[2] = {static_cast<hsize_t>(tile), 0}, count[2] = {1, width};
  h5::check(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr), "select progress");
  h5::Handle mspace = h5::simple_space(std::vector<hsize_t>(count, count + rank));
  h5::check(H5Dwrite(dset, mem_type, mspace, fspace, H5P_DEFAULT, data), "write progress");
}

}  // namespace

namespace {

void stop_if_asked(const std::atomic<bool>* cancel) {
  if (cancel && cancel->load()) throw CreationStopped("the creation of the atlas was stopped");
}

/// Calls `write(box)` for boxes that cover the problem grid in order, each a whole number of
/// tiles: slabs of the outermost dimension of at most about 32 MB of a field whose problems take
/// `bytes_per_problem` each, or single tiles where even a slab one tile thick is larger. (Fewer,
/// larger writes: HDF5's cost per write dominates a pass over the file tile by tile.)
template <class Write>
void for_each_fill_box(const ScanSpace& space, double bytes_per_problem, Write&& write) {
  const std::vector<long long>& dims = space.dims();
  double per_index = bytes_per_problem;
  for (std::size_t k = 1; k < dims.size(); ++k) per_index *= static_cast<double>(dims[k]);
  const long long thick = space.tile_shape()[0];
  constexpr double budget = 32e6;
  if (static_cast<double>(thick) * per_index > budget) {
    for (long long t = 0; t < space.tile_count(); ++t) write(space.tile_box(t));
    return;
  }
  const long long step = thick * std::max(1LL, static_cast<long long>(budget / (static_cast<double>(thick) * per_index)));
  for (long long s = 0; s < dims[0]; s += step) {
    Box b{std::vector<long long>(dims.size(), 0), dims};
    b.start[0] = s;
    b.count[0] = std::min(step, dims[0] - s);
    write(b);
  }
}

/// Writes every field's fill value (docs/atlas.md: what reads as missing), so that a problem not
/// computed yet reads as missing in every field; a stop is honoured between writes however large
/// the atlas.
void fill_fields(hid_t file, const std::vector<FieldLayout>& layouts, const Job& job, const ScanSpace& space,
                 const std::atomic<bool>* cancel) {
  auto last_note = std::chrono::steady_clock::now();
  std::vector<unsigned char> fill;
  for (std::size_t n = 0; n < layouts.size(); ++n) {
    const FieldLayout& f = layouts[n];
    const h5::Handle dataset(H5Dopen2(file, field_name(f.field), H5P_DEFAULT), "open a field");
    const std::size_t element = H5Tget_size(f.mem_type);
    const void* value = fill_value(field_spec(f.field).element);
    const double members = f.per_grid_point ? static_cast<double>(job.ensemble.count) : 1.0;
    for_each_fill_box(space, field_entry_bytes(f) / members, [&](const Box& problems) {
      stop_if_asked(cancel);
      const Box box = f.per_grid_point ? grid_points(problems, job.ensemble.present) : problems;
      double entries = static_cast<double>(box.size());
      for (hsize_t t : f.trailing) entries *= static_cast<double>(t);
      const std::size_t bytes = static_cast<std::size_t>(entries) * element;
      if (fill.size() < bytes) {  // the largest box so far: the pattern repeated over it
        fill.resize(bytes);
        for (std::size_t i = 0; i < bytes; i += element) std::memcpy(fill.data() + i, value, element);
      }
      write_box(dataset, box, f.trailing, f.mem_type, fill.data());
      if (std::chrono::steady_clock::now() - last_note > std::chrono::seconds(10)) {
        spdlog::info("creating the atlas: writing the fill values of field {} of {}", n + 1, layouts.size());
        last_note = std::chrono::steady_clock::now();
      }
    });
    fill.clear();  // the next field's element may differ
  }
}

}  // namespace

namespace {

/// A scan's part of the atlas in `file` (the root for level 0, a level's group): its sizes, the
/// coordinate variables, the fields (holding their fill values) and the progress tables.
void write_scan_group(hid_t file, const Job& job, const ScanSpace& space, const std::atomic<bool>* cancel) {
  const ModelInfo& model = find_model(job.model);
  const std::vector<FieldLayout> layouts = field_layouts(job, model);
  h5::write_attribute(file, "tile_size", job.tile_size);
  h5::write_attribute(file, "problem_count", space.problem_count());
  h5::write_attribute(file, "tile_count", space.tile_count());
  h5::write_attribute(file, "dimensions", space.dim_names());

  std::vector<std::string> trailing_dims;
  for (const FieldLayout& f : layouts) trailing_dims.insert(trailing_dims.end(), f.trailing_dims.begin(), f.trailing_dims.end());
  const AtlasCoordinates coords = write_coordinates(file, job, model, space, trailing_dims);

  // Fields: problem dimensions first, chunked by tile, allocated at creation so that parallel
  // writes never touch metadata, and holding their fill value until a tile is written.
  for (const FieldLayout& f : layouts) {
    std::vector<hsize_t> dims, chunk;
    const std::size_t problem_dims = space.dims().size() - (f.per_grid_point ? 1 : 0);
    for (std::size_t k = 0; k < problem_dims; ++k) {
      dims.push_back(static_cast<hsize_t>(space.dims()[k]));
      chunk.push_back(static_cast<hsize_t>(space.tile_shape()[k]));
    }
    for (hsize_t t : f.trailing) {
      dims.push_back(t);
      chunk.push_back(t);
    }
    const FieldSpec& spec = field_spec(f.field);
    h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), "dcpl");
    h5::check(H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data()), "chunk");
    h5::check(H5Pset_alloc_time(dcpl, H5D_ALLOC_TIME_EARLY), "early allocation");
    h5::check(H5Pset_fill_value(dcpl, f.mem_type, fill_value(spec.element)), "fill value");
    // Written below, in slabs (fill_fields), interruptibly: not by HDF5 at allocation.
    h5::check(H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER), "fill time");
    h5::Handle fspace = h5::simple_space(dims);
    const char* name = field_name(f.field);
    h5::Handle d(H5Dcreate2(file, name, f.file_type, fspace, H5P_DEFAULT, dcpl, H5P_DEFAULT), std::string("create /") + name);
    write_field_attributes(d, f, coords.auxiliary);  // every field has every axis's dimension
    std::vector<std::string> dim_labels(space.dim_names().begin(), space.dim_names().begin() + static_cast<long>(problem_dims));
    for (const std::string& t : f.trailing_dims) dim_labels.push_back(t);
    h5::write_attribute(d, "dimensions", dim_labels);
    attach_coordinates(d, coords, problem_dims, f.trailing_dims, space.dim_names());
  }

  h5::Handle progress(H5Gcreate2(file, "progress", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create /progress");
  const hsize_t nt = static_cast<hsize_t>(space.tile_count());
  const ProgressCoordinates tiles = write_progress_coordinates(progress, space.tile_count(), atlas_status_columns);
  const unsigned char zero = 0;
  const long long zero_ll = 0;
  const auto with_tiles = [&](h5::Handle d, const std::string& long_name) {
    h5::write_attribute(d, "long_name", long_name);
    h5::check(H5DSattach_scale(d, tiles.tile, 0), "attach /progress/tile");
    return d;
  };
  with_tiles(make_progress(progress, "tile_done", H5T_STD_U8LE, {nt}, &zero), "1 when the tile's results are complete and durable");
  h5::Handle counts = with_tiles(make_progress(progress, "tile_status_counts", H5T_STD_I64LE, {nt, atlas_status_columns}, &zero_ll),
                                 "problems of the tile per status code");
  h5::check(H5DSattach_scale(counts, tiles.status_code, 1), "attach /progress/status_code");
  // Provenance as netCDF character arrays (tiles x width): parallel HDF5 writes no
  // variable-length strings, and the netCDF library reads no fixed-length ones.
  for (const auto& [name, width, what] :
       {std::tuple{"tile_backend", provenance_backend_chars, "backend that computed the tile"},
        std::tuple{"tile_build", provenance_build_chars, "build of odeatlas that computed the tile"},
        std::tuple{"tile_host", provenance_host_chars, "host of the rank that computed the tile"}}) {
    const std::string chars = std::string(name).substr(5) + "_chars";  // backend_chars, ...
    h5::Handle width_dim = h5::netcdf_dimension(progress, chars, static_cast<hsize_t>(width));
    h5::Handle type = h5::char_type();
    h5::Handle d = with_tiles(make_progress(progress, name, type, {nt, static_cast<hsize_t>(width)}, nullptr), what);
    h5::check(H5DSattach_scale(d, width_dim, 1), "attach a character dimension");
  }
  stop_if_asked(cancel);
  fill_fields(file, layouts, job, space, cancel);
}

}  // namespace

void write_empty_atlas(const std::string& tmp, const Job& job, const ScanSpace& space, const AtlasOrigin& origin,
                       const std::atomic<bool>* cancel) {
  const ModelInfo& model = find_model(job.model);
  {
    h5::Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create " + tmp);
    h5::write_attribute(file, "odeatlas_format", std::string(atlas_format));
    write_file_attributes(file, job, origin.history);
    h5::write_attribute(file, "job_text", job.text);
    h5::write_attribute(file, "job_hash", job.hash);
    h5::write_attribute(file, "job_source", origin.job_source);
    h5::write_attribute(file, "code_version", origin.code_version);
    h5::write_attribute(file, "model", job.model);
    std::vector<std::string> pnames, punits;
    for (const ParameterSpec& p : model.parameters) {
      pnames.push_back(p.name);
      punits.push_back(p.unit);
    }
    h5::write_attribute(file, "parameter_names", pnames);
    h5::write_attribute(file, "parameter_units", punits);
    h5::write_attribute(file, "parameter_values", job.parameters);
    h5::write_attribute(file, "initial_state", job.initial_state);
    h5::write_attribute(file, "solver", solver_description(resolved_solver(job)));
    if (!origin.resolved_settings.empty()) h5::write_attribute(file, "resolved_settings", origin.resolved_settings);
    if (!origin.resolved_problem.empty()) h5::write_attribute(file, "resolved_problem", origin.resolved_problem);
    write_scan_group(file, job, space, cancel);
    h5::write_attribute(file, "created", origin.created);
    h5::check(H5Fflush(file, H5F_SCOPE_GLOBAL), "flush");
  }
}

AtlasOrigin new_atlas_origin(const Job& job) {
  AtlasOrigin o;
  o.job_source = job.source;
  o.code_version = build_description();
  o.resolved_settings = resolved_settings(job);
  o.resolved_problem = resolved_problem(job);
  o.created = static_cast<double>(std::time(nullptr));
  o.history = history_line(command_line());
  return o;
}

std::string creating_path(const std::string& path) { return path + ".creating-" + std::to_string(getpid()); }

std::vector<std::string> leftover_creations(const std::string& path) {
  std::vector<std::string> out;
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::absolute(path, ec);
  const std::string prefix = p.filename().string() + ".creating-";
  for (const auto& entry : std::filesystem::directory_iterator(p.parent_path(), ec))
    if (entry.path().filename().string().rfind(prefix, 0) == 0) out.push_back(entry.path().string());
  return out;
}

namespace {

/// Writes the atlas at `path` anew: `write(tmp)` makes the whole file under the temporary name,
/// which then replaces `path` (nothing at `path` changes until that rename). A failure removes
/// the temporary file and names a full disk.
template <class Write>
void write_then_rename(const std::string& path, const Job& job, const ScanSpace& space, Write&& write) {
  h5::quiet_errors();
  const std::string tmp = creating_path(path);
  try {
    write(tmp);
  } catch (const CreationStopped&) {
    std::remove(tmp.c_str());
    throw;
  } catch (const std::exception& e) {
    std::remove(tmp.c_str());
    // A failed write has no errno that HDF5 passes on: judge by the space that is left.
    const FileSystemSpace fs = file_system_of(path);
    const double needed = atlas_budget(job, space, 1).atlas_bytes;
    if (fs.known && fs.free_bytes < needed)
      throw std::runtime_error(fmt::format("no space left on {} for {} (needed about {}, {} free): nothing was written",
                                           describe_file_system(fs, path), path, format_bytes(needed), format_bytes(fs.free_bytes)));
    throw std::runtime_error(std::string(e.what()) + " while creating " + path + " (nothing was written)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename " + tmp + " to " + path);
  }
}

/// Makes what was written to `path` durable before the rename that publishes it.
void sync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw std::runtime_error("cannot open " + path + " to sync it: " + std::strerror(errno));
  const int rc = fsync(fd);
  const int saved = errno;
  ::close(fd);
  if (rc != 0 && saved != EINVAL && saved != EROFS) throw std::runtime_error("cannot sync " + path + ": " + std::strerror(saved));
}

}  // namespace

void create_atlas(const std::string& path, const Job& job, const ScanSpace& space, const std::atomic<bool>* cancel) {
  write_then_rename(path, job, space, [&](const std::string& tmp) {
    write_empty_atlas(tmp, job, space, new_atlas_origin(job), cancel);
    sync_file(tmp);
  });
  reset_run_log(path);
}

std::string level_group(int level) { return "/levels/" + std::to_string(level); }

namespace {

/// Batch `space.plane()->batch`'s group in the open atlas `file`: its level, coordinates, fields
/// (fill values), progress tables and the cells of the level before that made it.
void write_level_group(hid_t file, const Job& job, const ScanSpace& space, const std::vector<refine::LatticeIndex>& refined_cells,
                       const std::atomic<bool>* cancel) {
  const LevelPlane& plane = *space.plane();
  if (H5Lexists(file, "levels", H5P_DEFAULT) <= 0) {
    h5::Handle levels(H5Gcreate2(file, "levels", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create /levels");
    const Axis &a = job.axes[static_cast<std::size_t>(plane.axis_a)], &b = job.axes[static_cast<std::size_t>(plane.axis_b)];
    h5::write_attribute(levels, "refined_axes", std::vector<std::string>{a.label, b.label});
    h5::write_attribute(levels, "factor", static_cast<long long>(job.refine.factor));
    h5::write_attribute(levels, "refine_rules", job.refine.rules_text);
  }
  const std::string name = level_group(plane.batch);
  h5::Handle group(H5Gcreate2(file, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create " + name);
  h5::write_attribute(group, "level", static_cast<long long>(plane.level));
  h5::write_attribute(group, "scale", plane.scale);
  h5::write_attribute(group, "lattice_shape",
                      std::vector<long long>{(job.axes[static_cast<std::size_t>(plane.axis_a)].size() - 1) * plane.scale + 1,
                                             (job.axes[static_cast<std::size_t>(plane.axis_b)].size() - 1) * plane.scale + 1});
  write_scan_group(group, job, space, cancel);
  // The cells of the level before whose refinement made this level (its lattice indices).
  std::vector<long long> cells;
  for (const refine::LatticeIndex& c : refined_cells) {
    cells.push_back(c.i);
    cells.push_back(c.j);
  }
  h5::Handle cell_dim = h5::netcdf_dimension(group, "refined_cell", static_cast<hsize_t>(refined_cells.size()));
  h5::Handle corner_dim = h5::netcdf_dimension(group, "lattice_axis", 2);
  h5::Handle d = h5::write_dataset(group, "refined_cells", cells, {static_cast<hsize_t>(refined_cells.size()), 2});
  h5::write_attribute(d, "long_name", std::string("cells of the level before (their corner of lowest lattice indices i, j) "
                                                  "refined into this level"));
  h5::check(H5DSattach_scale(d, cell_dim, 0), "attach refined_cell");
  h5::check(H5DSattach_scale(d, corner_dim, 1), "attach lattice_axis");
}

/// Room the journal of a batch's addition may take beyond the batch itself.
constexpr double journal_allowance = 1024.0 * 1024;

}  // namespace

void add_level(const std::string& path, const Job& job, const ScanSpace& space, const std::vector<refine::LatticeIndex>& refined_cells,
               const std::atomic<bool>* cancel) {
  const LevelPlane& plane = *space.plane();
  // The batch goes into the atlas in place, through a rollback journal (atlas_journal.hpp): the
  // disk needs room for the batch and the journal (the old bytes of the metadata HDF5
  // rewrites: kilobytes), checked before any file work.
  const double needed = atlas_budget(job, space, 1).atlas_bytes + journal_allowance;
  const FileSystemSpace fs = file_system_of(path);
  if (fs.known && fs.free_bytes < needed)
    throw std::runtime_error(fmt::format("no space left on {} to add batch {} to {} (about {} needed, {} free); nothing was written",
                                         describe_file_system(fs, path), plane.batch, path, format_bytes(needed),
                                         format_bytes(fs.free_bytes)));
  h5::quiet_errors();
  const auto started = std::chrono::steady_clock::now();
  JournaledChange change(path);  // nothing written yet if this fails; past here its destructor rolls back
  try {
    {
      h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDWR, change.fapl()), "open " + path + " to add a batch");
      write_level_group(file, job, space, refined_cells, cancel);
      h5::check(H5Fflush(file, H5F_SCOPE_GLOBAL), "flush");
    }
    change.commit();
  } catch (const CreationStopped&) {
    throw;  // rolled back: the atlas as it was
  } catch (const std::exception& e) {
    // What the journal's driver met, if anything: HDF5 only hears that a write failed.
    const std::string what = change.failure().empty() ? e.what() : change.failure();
    const FileSystemSpace now = file_system_of(path);
    if (change.failure_errno() == ENOSPC || (now.known && now.free_bytes < needed))
      throw std::runtime_error(fmt::format("no space left on {} while adding batch {} to {} ({}; about {} needed, {} free): the "
                                           "atlas is as it was", describe_file_system(now, path), plane.batch, path, what,
                                           format_bytes(needed), format_bytes(now.known ? now.free_bytes : 0.0)));
    throw std::runtime_error(what + " while adding batch " + std::to_string(plane.batch) + " to " + path + " (the atlas is as it was)");
  }
  spdlog::debug("{}: batch {} written in place in {:.3f} s: {} writes, {} ({} of old bytes journaled)", path, plane.batch,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), change.counts().writes,
                format_bytes(static_cast<double>(change.counts().bytes_written)),
                format_bytes(static_cast<double>(change.counts().bytes_journaled)));
}

ParallelAtlas::ParallelAtlas(const std::string& path, MPI_Comm comm, const Job& job, const ScanSpace& space, const std::string& group,
                             long long log_offset)
    : path_(path), job_(job), space_(space), log_offset_(log_offset) {
  h5::quiet_errors();
  h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS), "fapl");
  h5::check(H5Pset_fapl_mpio(fapl, comm, MPI_INFO_NULL), "mpio driver");
  file_ = h5::Handle(H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl), "open " + path + " for writing");
  const ModelInfo& model = find_model(job.model);
  for (const FieldLayout& f : field_layouts(job, model))
    fields_.push_back({f.field, h5::Handle(H5Dopen2(file_, (group + "/" + field_name(f.field)).c_str(), H5P_DEFAULT), "open field"),
                       f.mem_type, f.trailing, f.per_grid_point});
  const auto open = [&](const char* name) {
    const std::string p = group + "/progress/" + name;
    return h5::Handle(H5Dopen2(file_, p.c_str(), H5P_DEFAULT), "open " + p);
  };
  done_ = open("tile_done");
  counts_ = open("tile_status_counts");
  const auto optional = [&](const char* name) {
    return H5Lexists(file_, (group + "/progress/" + name).c_str(), H5P_DEFAULT) > 0 ? open(name) : h5::Handle();
  };
  backend_ = optional("tile_backend");
  build_ = optional("tile_build");
  host_ = optional("tile_host");
  sync_fd_ = ::open(path.c_str(), O_RDONLY);
  if (sync_fd_ < 0) throw std::runtime_error("cannot open " + path + " to sync it: " + std::strerror(errno));
}

ParallelAtlas::~ParallelAtlas() {
  if (sync_fd_ >= 0) ::close(sync_fd_);
}

void ParallelAtlas::sync() {
  // fsync flushes every dirty page of the file on this client, whichever descriptor wrote it
  // (MPI-IO writes through the same page cache: ROMIO's pwrite).
  if (fsync(sync_fd_) != 0 && errno != EINVAL && errno != EROFS)
    throw std::runtime_error("cannot make " + path_ + " durable (fsync): " + std::strerror(errno));
}

void ParallelAtlas::write_fields(const TileResult& result) {
  const Box box = space_.tile_box(result.tile);
  const Box grid_box = grid_points(box, job_.ensemble.present);
  Attractors attractors;
  if (needs_attractors(job_))
    attractors = group_attractors(result.batch, static_cast<int>(job_.ensemble.count), static_cast<int>(job_.initial_state.size()),
                                  kept_section_points(job_), job_.period_tolerance);
  FieldValues values;
  for (Dataset& d : fields_) {
    field_values(field_spec(d.field), result, job_, attractors, values);
    write_box(d.id, d.per_grid_point ? grid_box : box, d.trailing, d.mem_type, values.data);
  }
}

namespace {

/// Writes `text` into row `tile` of a character array (tiles x width; cut to its width).
void write_fixed_string(hid_t dset, long long tile, const std::string& text) {
  if (dset < 0) return;
  h5::Handle fspace(H5Dget_space(dset), "dataspace");
  hsize_t dims[2] = {0, 0};
  H5Sget_simple_extent_dims(fspace, dims, nullptr);
  std::string padded = text.substr(0, dims[1]);
  padded.resize(dims[1], '\0');
  h5::Handle chars = h5::char_type();
  write_entry(dset, tile, dims[1], chars, padded.data());
}

}  // namespace

TileDone summarize_tile(const TileResult& result) {
  TileDone d;
  d.tile = result.tile;
  for (int s : result.batch.get<Output::status>())
    if (s >= 0 && s < atlas_status_columns) ++d.counts[s];
  d.seconds = result.seconds;
  d.backend = result.backend;
  return d;
}

void ParallelAtlas::mark_done(const TileDone& result, int rank, const TileProvenance& provenance) {
  const unsigned char one = 1;
  write_entry(counts_, result.tile, atlas_status_columns, H5T_NATIVE_LLONG, result.counts);
  write_fixed_string(backend_, result.tile, provenance.backend);
  write_fixed_string(build_, result.tile, provenance.build);
  write_fixed_string(host_, result.tile, provenance.host);
  write_entry(done_, result.tile, 1, H5T_NATIVE_UCHAR, &one);  // last: the tile is complete
  const double finished = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  append_tile_timing(path_, log_offset_ + result.tile, TileTiming{result.seconds, finished, rank, result.backend});
}

void ParallelAtlas::close() {
  fields_.clear();
  done_.reset();
  counts_.reset();
  backend_.reset();
  build_.reset();
  host_.reset();
  file_.reset();
}

}  // namespace odeatlas

// The atlas: creation, identity, parallel tile writes.
#include "src/atlas/atlas.hpp"

#include <fmt/format.h>
#include <hdf5_hl.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sys/stat.h>

#include <filesystem>

#include "src/atlas/atlas_budget.hpp"
#include "src/atlas/field_layout.hpp"
#include "src/atlas/field_values.hpp"
#include "src/atlas/run_log.hpp"
#include "src/job/resolved_settings.hpp"
#include "src/scan/attractors.hpp"
#include "src/model_catalog.hpp"
#include "src/util/build_info.hpp"
#include "src/util/disk_space.hpp"
#include "src/util/huge_pages.hpp"

namespace odeatlas {
namespace {

h5::Handle make_coordinate(hid_t group, const std::string& name, const std::vector<double>& values, const std::string& unit) {
  h5::Handle space = h5::simple_space({values.size()});
  h5::Handle d(H5Dcreate2(group, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create /coords/" + name);
  h5::check(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "write /coords/" + name);
  if (!unit.empty()) h5::write_attribute(d, "units", unit);
  return d;
}

h5::Handle make_string_coordinate(hid_t group, const std::string& name, const std::vector<std::string>& values) {
  h5::Handle t = h5::string_type();
  h5::Handle space = h5::simple_space({values.size()});
  h5::Handle d(H5Dcreate2(group, name.c_str(), t, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create /coords/" + name);
  std::vector<const char*> p;
  for (const std::string& s : values) p.push_back(s.c_str());
  h5::check(H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), "write /coords/" + name);
  return d;
}

h5::Handle make_progress(hid_t group, const char* name, hid_t type, const std::vector<hsize_t>& dims, const void* fill) {
  h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), "dcpl");
  h5::check(H5Pset_alloc_time(dcpl, H5D_ALLOC_TIME_EARLY), "early allocation");
  h5::check(H5Pset_fill_value(dcpl, type, fill), "fill value");
  h5::Handle space = h5::simple_space(dims);
  return h5::Handle(H5Dcreate2(group, name, type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), std::string("create /progress/") + name);
}

}  // namespace

AtlasIdentity inspect_atlas(const std::string& path) {
  AtlasIdentity id;
  struct stat st;
  if (stat(path.c_str(), &st) != 0) return id;
  id.exists = true;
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
  if (!h5::has_attribute(file, "odeatlas_format") ||
      h5::read_string_attribute(file, "odeatlas_format") != atlas_format || !h5::has_attribute(file, "job_hash")) {
    id.problem = path + " is an HDF5 file but not an odeatlas atlas";
    return id;
  }
  id.is_atlas = true;
  id.job_hash = h5::read_string_attribute(file, "job_hash");
  if (h5::has_attribute(file, "job_text")) id.job_text = h5::read_string_attribute(file, "job_text");
  if (h5::has_attribute(file, "resolved_settings")) id.resolved_settings = h5::read_string_attribute(file, "resolved_settings");
  if (h5::has_attribute(file, "resolved_problem")) id.resolved_problem = h5::read_string_attribute(file, "resolved_problem");
  if (h5::has_attribute(file, "solver")) id.solver = h5::read_string_attribute(file, "solver");
  if (h5::has_attribute(file, "code_version")) id.code_version = h5::read_string_attribute(file, "code_version");
  return id;
}

namespace {

/// Writes `data` (row-major over the box, then the trailing dims) into the box of a dataset.
void write_box(hid_t dset, const Box& box, const std::vector<hsize_t>& trailing, hid_t mem_type, const void* data) {
  std::vector<hsize_t> start, count;
  for (std::size_t k = 0; k < box.start.size(); ++k) {
    start.push_back(static_cast<hsize_t>(box.start[k]));
    count.push_back(static_cast<hsize_t>(box.count[k]));
  }
  for (hsize_t t : trailing) {
    start.push_back(0);
    count.push_back(t);
  }
  h5::Handle fspace(H5Dget_space(dset), "dataspace");
  h5::check(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), "select tile");
  h5::Handle mspace = h5::simple_space(count);
  h5::check(H5Dwrite(dset, mem_type, mspace, fspace, H5P_DEFAULT, data), "write tile");
}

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

/// Writes every value of `status` (-1: not computed) tile by tile, so that a stop is honoured
/// between tiles however large the atlas.
void fill_status(hid_t status, const ScanSpace& space, const std::atomic<bool>* cancel) {
  std::vector<signed char> not_computed;
  for (long long t = 0; t < space.tile_count(); ++t) {
    if ((t & 63) == 0) stop_if_asked(cancel);
    const Box box = space.tile_box(t);
    not_computed.assign(static_cast<std::size_t>(box.size()), -1);
    write_box(status, box, {}, H5T_NATIVE_SCHAR, not_computed.data());
  }
}

/// The whole new atlas at `tmp`, every dataset allocated, closed on return.
void write_new_atlas(const std::string& tmp, const Job& job, const ScanSpace& space, const std::atomic<bool>* cancel) {
  const ModelInfo& model = find_model(job.model);
  {
    h5::Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create " + tmp);
    h5::write_attribute(file, "odeatlas_format", std::string(atlas_format));
    h5::write_attribute(file, "job_text", job.text);
    h5::write_attribute(file, "job_hash", job.hash);
    h5::write_attribute(file, "job_source", job.source);
    h5::write_attribute(file, "code_version", build_description());
    h5::write_attribute(file, "model", job.model);
    std::vector<std::string> pnames, punits, dnames;
    for (const ParameterSpec& p : model.parameters) {
      pnames.push_back(p.name);
      punits.push_back(p.unit);
    }
    h5::write_attribute(file, "parameter_names", pnames);
    h5::write_attribute(file, "parameter_units", punits);
    h5::write_attribute(file, "parameter_values", job.parameters);
    h5::write_attribute(file, "initial_state", job.initial_state);
    h5::write_attribute(file, "solver", solver_description(job.solver));
    h5::write_attribute(file, "resolved_settings", resolved_settings(job));
    h5::write_attribute(file, "resolved_problem", resolved_problem(job));
    h5::write_attribute(file, "tile_size", job.tile_size);
    h5::write_attribute(file, "problem_count", space.problem_count());
    h5::write_attribute(file, "tile_count", space.tile_count());
    h5::write_attribute(file, "dimensions", space.dim_names());
    h5::write_attribute(file, "created", static_cast<double>(std::time(nullptr)));

    // Coordinates, attached as dimension scales below.
    h5::Handle coords(H5Gcreate2(file, "coords", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create /coords");
    std::vector<std::vector<h5::Handle>> dim_scales;  // per problem dimension
    for (const Axis& a : job.axes) {
      std::vector<h5::Handle> scales;
      for (std::size_t t = 0; t < a.targets.size(); ++t) {
        const AxisTarget& target = a.targets[t];
        const std::string unit = target.kind == AxisTarget::parameter ? model.parameters[static_cast<std::size_t>(target.index)].unit : "state";
        scales.push_back(make_coordinate(coords, target.name, a.values[t], unit));
      }
      dim_scales.push_back(std::move(scales));
    }
    if (job.ensemble.present) {
      std::vector<double> m(static_cast<std::size_t>(job.ensemble.count));
      for (std::size_t i = 0; i < m.size(); ++i) m[i] = double(i);
      std::vector<h5::Handle> s;
      s.push_back(make_coordinate(coords, "member", m, ""));
      dim_scales.push_back(std::move(s));
    }
    if (job.axes.empty() && !job.ensemble.present) {
      std::vector<h5::Handle> s;
      s.push_back(make_coordinate(coords, "problem", {0.0}, ""));
      dim_scales.push_back(std::move(s));
    }
    std::vector<std::string> comp_names, event_names;
    for (int c : job.components) comp_names.push_back("y" + std::to_string(c + 1));
    for (const EventSpec& e : model.events) event_names.push_back(e.name);
    h5::Handle comp = make_string_coordinate(coords, "component", comp_names);
    h5::Handle collapse_values = make_string_coordinate(coords, "collapse_value", {"y1_max", "y1_min_after_max"});
    h5::Handle attractor_slots;
    if (job.ensemble.present) {
      std::vector<double> k(static_cast<std::size_t>(job.ensemble.count));
      for (std::size_t i = 0; i < k.size(); ++i) k[i] = double(i);
      attractor_slots = make_coordinate(coords, "attractor_index", k, "");
      h5::check(H5DSset_scale(attractor_slots, nullptr), "set scale");
    }
    h5::Handle events = event_names.empty() ? h5::Handle() : make_string_coordinate(coords, "event", event_names);
    h5::Handle times;
    if (job.protocol.section_period > 0) {
      // A fixed period gives sample times; a per-problem global period gives sample numbers
      // (sample k is at t0 + (transient + 1 + k) T of each problem's T).
      std::vector<double> t;
      const int kept = kept_section_points(job), first = job.protocol.transient_periods + job.protocol.recorded_periods - kept;
      for (int k = 0; k < kept; ++k)
        t.push_back(job.global_section ? double(first + 1 + k) : job.protocol.section_time(first + 1 + k));
      times = make_coordinate(coords, "section_time", t, job.global_section ? "global periods" : "time");
    }
    for (auto& scales : dim_scales)
      for (h5::Handle& s : scales) h5::check(H5DSset_scale(s, nullptr), "set scale");
    h5::check(H5DSset_scale(comp, nullptr), "set scale");
    h5::check(H5DSset_scale(collapse_values, nullptr), "set scale");
    if (events.valid()) h5::check(H5DSset_scale(events, nullptr), "set scale");
    if (times.valid()) h5::check(H5DSset_scale(times, nullptr), "set scale");

    // Fields: problem dimensions first, chunked by tile, allocated and filled at creation so
    // that parallel writes never touch metadata.
    for (const FieldLayout& f : field_layouts(job, model)) {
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
      h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), "dcpl");
      h5::check(H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data()), "chunk");
      h5::check(H5Pset_alloc_time(dcpl, H5D_ALLOC_TIME_EARLY), "early allocation");
      const double nan = NAN;
      const signed char not_computed = -1;
      const long long minus_one = -1;
      const void* fill = f.mem_type == H5T_NATIVE_DOUBLE ? static_cast<const void*>(&nan)
                         : f.mem_type == H5T_NATIVE_SCHAR ? static_cast<const void*>(&not_computed)
                                                          : static_cast<const void*>(&minus_one);
      h5::check(H5Pset_fill_value(dcpl, f.mem_type, fill), "fill value");
      // Only `status` is filled at creation (-1: not computed); the bulky fields are allocated
      // but not written, so creating a campaign-sized atlas costs metadata, not a pass over
      // the file (their values for problems not yet computed are unspecified, usually 0).
      // `status` is then written tile by tile (fill_status), interruptibly.
      h5::check(H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER), "fill time");
      h5::Handle fspace = h5::simple_space(dims);
      const char* name = field_name(f.field);
      h5::Handle d(H5Dcreate2(file, name, f.file_type, fspace, H5P_DEFAULT, dcpl, H5P_DEFAULT), std::string("create /") + name);
      h5::write_attribute(d, "description", std::string(f.description));
      std::vector<std::string> dim_labels(space.dim_names().begin(), space.dim_names().begin() + static_cast<long>(problem_dims));
      for (const std::string& t : f.trailing_dims) dim_labels.push_back(t);
      h5::write_attribute(d, "dimensions", dim_labels);
      for (std::size_t k = 0; k < problem_dims; ++k) {
        h5::check(H5DSset_label(d, static_cast<unsigned>(k), space.dim_names()[k].c_str()), "label");
        for (h5::Handle& s : dim_scales[k]) h5::check(H5DSattach_scale(d, s, static_cast<unsigned>(k)), "attach scale");
      }
      for (std::size_t t = 0; t < f.trailing_dims.size(); ++t) {
        const unsigned k = static_cast<unsigned>(problem_dims + t);
        const std::string& td = f.trailing_dims[t];
        h5::check(H5DSset_label(d, k, td.c_str()), "label");
        hid_t s = td == "component" ? comp.get() : td == "event" ? events.get() : td == "collapse_value" ? collapse_values.get()
                : td == "attractor_index" ? attractor_slots.get() : times.get();
        h5::check(H5DSattach_scale(d, s, k), "attach scale");
      }
      if (const char* codes = field_spec(f.field).codes) h5::write_attribute(d, "codes", std::string(codes));
    }

    h5::Handle progress(H5Gcreate2(file, "progress", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create /progress");
    const hsize_t nt = static_cast<hsize_t>(space.tile_count());
    const unsigned char zero = 0;
    const long long zero_ll = 0;
    make_progress(progress, "tile_done", H5T_STD_U8LE, {nt}, &zero);
    make_progress(progress, "tile_status_counts", H5T_STD_I64LE, {nt, atlas_status_columns}, &zero_ll);
    for (const auto& [name, width] : {std::pair{"tile_backend", provenance_backend_chars}, std::pair{"tile_build", provenance_build_chars},
                                      std::pair{"tile_host", provenance_host_chars}}) {
      h5::Handle type = h5::fixed_string_type(width);
      const std::string empty(static_cast<std::size_t>(width), '\0');
      make_progress(progress, name, type, {nt}, empty.data());
    }
    stop_if_asked(cancel);
    h5::Handle status(H5Dopen2(file, "/status", H5P_DEFAULT), "open /status");
    fill_status(status, space, cancel);
    h5::check(H5Fflush(file, H5F_SCOPE_GLOBAL), "flush");
  }
}

/// Allocates the disk blocks of the file's unwritten parts (the fields are allocated in the
/// file but not written: holes), so that a full disk shows now, not hours into the scan.
/// Metadata-only where the file system implements fallocate (ext4, XFS, Lustre, GPFS, NFS 4.2);
/// skipped where it does not.
void reserve_blocks(const std::string& tmp) {
  const int fd = ::open(tmp.c_str(), O_RDWR);
  if (fd < 0) throw std::runtime_error("cannot reopen " + tmp + ": " + std::strerror(errno));
  struct stat st;
  int failure = 0;
  if (fstat(fd, &st) == 0 && st.st_size > 0 && fallocate(fd, 0, 0, st.st_size) != 0) failure = errno;
  ::close(fd);
  if (failure && failure != EOPNOTSUPP && failure != ENOSYS)
    throw std::runtime_error("cannot reserve the atlas's space: " + std::string(std::strerror(failure)));
}

}  // namespace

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

void create_atlas(const std::string& path, const Job& job, const ScanSpace& space, const std::atomic<bool>* cancel) {
  h5::quiet_errors();
  const std::string tmp = creating_path(path);
  try {
    write_new_atlas(tmp, job, space, cancel);
    stop_if_asked(cancel);
    reserve_blocks(tmp);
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
  reset_run_log(path);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename " + tmp + " to " + path);
  }
}

ParallelAtlas::ParallelAtlas(const std::string& path, MPI_Comm comm, const Job& job, const ScanSpace& space)
    : path_(path), job_(job), space_(space) {
  h5::quiet_errors();
  h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS), "fapl");
  h5::check(H5Pset_fapl_mpio(fapl, comm, MPI_INFO_NULL), "mpio driver");
  file_ = h5::Handle(H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl), "open " + path + " for writing");
  const ModelInfo& model = find_model(job.model);
  for (const FieldLayout& f : field_layouts(job, model))
    fields_.push_back({f.field, h5::Handle(H5Dopen2(file_, field_name(f.field), H5P_DEFAULT), "open field"), f.mem_type,
                       f.trailing, f.per_grid_point});
  done_ = h5::Handle(H5Dopen2(file_, "/progress/tile_done", H5P_DEFAULT), "open progress");
  counts_ = h5::Handle(H5Dopen2(file_, "/progress/tile_status_counts", H5P_DEFAULT), "open progress");
  const auto optional = [&](const char* name) {
    return H5Lexists(file_, name, H5P_DEFAULT) > 0 ? h5::Handle(H5Dopen2(file_, name, H5P_DEFAULT), name) : h5::Handle();
  };
  backend_ = optional("/progress/tile_backend");
  build_ = optional("/progress/tile_build");
  host_ = optional("/progress/tile_host");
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
  Box grid_box = box;  // the tile's grid points (tiles always hold whole member sets)
  if (job_.ensemble.present) {
    grid_box.start.pop_back();
    grid_box.count.pop_back();
  }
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

/// Writes `text` into entry `tile` of a fixed-length string dataset (cut to its width).
void write_fixed_string(hid_t dset, long long tile, const std::string& text) {
  if (dset < 0) return;
  h5::Handle type(H5Dget_type(dset), "string type");
  const std::size_t width = H5Tget_size(type);
  std::string padded = text.substr(0, width);
  padded.resize(width, '\0');
  h5::Handle fspace(H5Dget_space(dset), "dataspace");
  const hsize_t start = static_cast<hsize_t>(tile), count = 1;
  h5::check(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, &start, nullptr, &count, nullptr), "select provenance");
  h5::Handle mspace = h5::simple_space({1});
  h5::check(H5Dwrite(dset, type, mspace, fspace, H5P_DEFAULT, padded.data()), "write provenance");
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
  append_tile_timing(path_, result.tile, TileTiming{result.seconds, finished, rank, result.backend});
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

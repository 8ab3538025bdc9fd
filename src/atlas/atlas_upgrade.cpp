// Converting an atlas of the first layout (see atlas_upgrade.hpp).
#include "src/atlas/atlas_upgrade.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include "src/atlas/atlas.hpp"
#include "src/atlas/atlas_check.hpp"
#include "src/atlas/cf_attributes.hpp"
#include "src/atlas/field_layout.hpp"
#include "src/atlas/h5.hpp"
#include "src/atlas/run_log.hpp"
#include "src/atlas/tile_io.hpp"
#include "src/job/job_parser.hpp"
#include "src/model_catalog.hpp"
#include "src/util/build_info.hpp"
#include "src/util/command_line.hpp"
#include "src/util/errors.hpp"

namespace odeatlas {
namespace {

std::string optional_string(hid_t obj, const char* name) {
  return h5::has_attribute(obj, name) ? h5::read_string_attribute(obj, name) : std::string();
}

/// The identity of the run that began the old atlas, and its history so far.
AtlasOrigin old_origin(hid_t old) {
  AtlasOrigin o;
  o.job_source = optional_string(old, "job_source");
  o.code_version = optional_string(old, "code_version");
  o.resolved_settings = optional_string(old, "resolved_settings");
  o.resolved_problem = optional_string(old, "resolved_problem");
  if (h5::has_attribute(old, "created")) {
    h5::Handle a(H5Aopen(old, "created", H5P_DEFAULT), "open attribute created");
    h5::check(H5Aread(a, H5T_NATIVE_DOUBLE, &o.created), "read attribute created");
  }
  o.history = fmt::format("{}: begun by {} (layout {})\n{}", utc_timestamp(static_cast<std::time_t>(o.created)),
                          build_name(o.code_version), atlas_format_1,
                          history_line(command_line() + ": converted to the layout " + atlas_format));
  return o;
}

/// Copies a whole progress table (same shape and element in both files).
void copy_table(hid_t from, hid_t to, const char* name, hid_t mem_type, std::size_t element) {
  h5::Handle a(H5Dopen2(from, name, H5P_DEFAULT), std::string("open ") + name);
  h5::Handle b(H5Dopen2(to, name, H5P_DEFAULT), std::string("open ") + name);
  h5::Handle space(H5Dget_space(a), "dataspace");
  std::vector<unsigned char> data(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)) * element);
  if (data.empty()) return;
  h5::check(H5Dread(a, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), std::string("read ") + name);
  h5::check(H5Dwrite(b, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), std::string("write ") + name);
}

/// A provenance table: fixed-length strings in the old atlas, character arrays in the new.
void copy_provenance(hid_t from, hid_t to, const char* name, long long tiles) {
  if (H5Lexists(from, name, H5P_DEFAULT) <= 0) return;  // atlases from before provenance
  h5::Handle a(H5Dopen2(from, name, H5P_DEFAULT), std::string("open ") + name);
  h5::Handle b(H5Dopen2(to, name, H5P_DEFAULT), std::string("open ") + name);
  h5::Handle old_type(H5Dget_type(a), "string type");
  const std::size_t old_width = H5Tget_size(old_type);
  h5::Handle new_space(H5Dget_space(b), "dataspace");
  hsize_t dims[2] = {0, 0};
  H5Sget_simple_extent_dims(new_space, dims, nullptr);
  const std::size_t n = static_cast<std::size_t>(tiles), width = static_cast<std::size_t>(dims[1]);
  std::vector<char> old(n * old_width), now(n * width, '\0');
  if (n == 0) return;
  h5::check(H5Dread(a, old_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, old.data()), std::string("read ") + name);
  for (std::size_t t = 0; t < n; ++t)
    for (std::size_t c = 0; c < std::min(old_width, width); ++c) now[t * width + c] = old[t * old_width + c];
  h5::Handle chars = h5::char_type();
  h5::check(H5Dwrite(b, chars, H5S_ALL, H5S_ALL, H5P_DEFAULT, now.data()), std::string("write ") + name);
}

void sync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0 || fsync(fd) != 0) {
    if (fd >= 0) ::close(fd);
    throw std::runtime_error("cannot make " + path + " durable (fsync)");
  }
  ::close(fd);
}

/// Writes the converted atlas at `tmp`.
long long write_converted(const std::string& source, const std::string& tmp, hid_t old, const Job& job, const std::atomic<bool>* cancel) {
  const ScanSpace space(job);
  write_empty_atlas(tmp, job, space, old_origin(old), cancel);
  h5::Handle now(H5Fopen(tmp.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), "open " + tmp);
  copy_table(old, now, "/progress/tile_done", H5T_NATIVE_UCHAR, 1);
  copy_table(old, now, "/progress/tile_status_counts", H5T_NATIVE_LLONG, sizeof(long long));
  for (const char* name : {"/progress/tile_backend", "/progress/tile_build", "/progress/tile_host"})
    copy_provenance(old, now, name, space.tile_count());
  const std::vector<unsigned char> done = h5::read_all<unsigned char>(old, "/progress/tile_done", H5T_NATIVE_UCHAR);
  std::vector<unsigned char> buffer;
  for (const FieldLayout& f : field_layouts(job, find_model(job.model))) {
    const std::string name = std::string("/") + field_name(f.field);
    h5::Handle a(H5Dopen2(old, name.c_str(), H5P_DEFAULT), "open " + source + name);
    h5::Handle b(H5Dopen2(now, name.c_str(), H5P_DEFAULT), "open " + tmp + name);
    for (long long t = 0; t < space.tile_count(); ++t) {
      if (!done[static_cast<std::size_t>(t)]) continue;
      if (cancel && cancel->load()) throw CreationStopped("the conversion was stopped");
      const Box box = f.per_grid_point ? grid_points(space.tile_box(t), job.ensemble.present) : space.tile_box(t);
      buffer.resize(static_cast<std::size_t>(box.size() * field_entry_bytes(f)));
      read_box(a, box, f.trailing, f.mem_type, buffer.data());
      write_box(b, box, f.trailing, f.mem_type, buffer.data());
    }
  }
  h5::check(H5Fflush(now, H5F_SCOPE_GLOBAL), "flush " + tmp);
  return std::count(done.begin(), done.end(), 1);
}

}  // namespace

UpgradeReport upgrade_atlas(const std::string& source, const std::string& target, const std::atomic<bool>* cancel) {
  h5::quiet_errors();
  UpgradeReport r;
  const AtlasIdentity id = inspect_atlas(source);
  if (!id.exists) throw InputError(source + ": no such file");
  if (id.is_atlas) {
    r.already_current = true;
    return r;
  }
  if (!id.is_atlas && !id.outdated) throw InputError(id.problem);
  AtlasCheck check;
  try {
    check = check_atlas(source, false);
  } catch (const std::runtime_error& e) {
    check.damage = std::string("it cannot be read (") + e.what() + ")";
  }
  if (!check.damage.empty()) throw InputError(source + " is damaged: " + check.damage + "; it was not converted");
  h5::Handle old(H5Fopen(source.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open " + source);
  const Job job = parse_job(h5::read_string_attribute(old, "job_text"), source + " (its job_text)");
  r.job_source = optional_string(old, "job_source");
  const std::string tmp = creating_path(target);
  try {
    r.tiles_kept = write_converted(source, tmp, old, job, cancel);
    sync_file(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  old.reset();
  if (source != target) {
    std::error_code ec;
    std::filesystem::copy_file(run_log_path(source), run_log_path(target), std::filesystem::copy_options::overwrite_existing, ec);
  }
  if (std::rename(tmp.c_str(), target.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename " + tmp + " to " + target);
  }
  r.tiles = check.tiles;
  return r;
}

}  // namespace odeatlas

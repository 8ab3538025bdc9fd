// The atlas: one HDF5 file per scan. Rank 0 creates it (serially, under a temporary name,
// then renames it, so a killed creation never leaves a half-made atlas); every rank then
// writes its tiles into whole chunks with independent MPI-IO, and a tile's progress flag is
// written only after its data, so a killed run leaves a readable atlas that resumes exactly.
#pragma once

#include <mpi.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include "src/atlas/h5.hpp"
#include "src/backends/backend.hpp"
#include "src/job/job.hpp"
#include "src/scan/scan_space.hpp"

namespace odeatlas {

/// The layout this build writes (docs/atlas.md): a netCDF-4 file with CF attributes.
constexpr const char* atlas_format = "odeatlas-atlas-2";
/// The first layout (coordinates in /coords, no fill values), before 2026-12-21: `odeatlas
/// upgrade` converts it.
constexpr const char* atlas_format_1 = "odeatlas-atlas-1";
constexpr int atlas_status_columns = 7;  ///< per-tile counts of status codes 0..6

/// What an existing file at an atlas path is.
struct AtlasIdentity {
  bool exists = false;
  bool is_atlas = false;
  std::string job_hash;
  std::string job_text;
  std::string resolved_settings;  ///< empty in atlases made before it was stored
  std::string resolved_problem;   ///< likewise
  std::string solver;             ///< the `solver` attribute
  std::string code_version;
  std::string format;    ///< its odeatlas_format
  bool outdated = false;  ///< an atlas of the first layout (is_atlas is false: it must be upgraded first)
  std::string problem;   ///< why it is not a usable atlas
};

/// Looks at `path` read-only, on one process; never modifies it.
AtlasIdentity inspect_atlas(const std::string& path);

/// Thrown by create_atlas when `cancel` was set: nothing was left behind.
struct CreationStopped : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The temporary name this process creates an atlas under (`path`.creating-PID).
std::string creating_path(const std::string& path);

/// Files left at `path`.creating-* by creations that did not finish (any process's).
std::vector<std::string> leftover_creations(const std::string& path);

/// What an atlas says about where it comes from: for a new scan this job, build, time and
/// command; an upgraded atlas keeps those of the run that began it.
struct AtlasOrigin {
  std::string job_source, code_version, resolved_settings, resolved_problem, history;
  double created = 0;  ///< Unix time
};
AtlasOrigin new_atlas_origin(const Job& job);

/// Writes a complete atlas for the job at `tmp` (overwriting it), every dataset allocated and
/// every field holding its fill value; serial. A set `cancel` stops it between tiles
/// (CreationStopped; `tmp` is left for the caller to remove).
void write_empty_atlas(const std::string& tmp, const Job& job, const ScanSpace& space, const AtlasOrigin& origin,
                       const std::atomic<bool>* cancel);

/// Creates a complete, empty atlas for the job at `path` (replacing any file there only at
/// the final rename). Serial: call on one rank. A set `cancel` stops it between steps
/// (CreationStopped); on any failure the temporary file is removed and a full disk is named.
void create_atlas(const std::string& path, const Job& job, const ScanSpace& space, const std::atomic<bool>* cancel = nullptr);

/// The group of batch `batch` (>= 1) of the refined levels: "/levels/BATCH" (docs/atlas.md).
std::string level_group(int batch);

/// The tile numbers of batch `batch` in the run log are its own plus this.
constexpr long long level_log_offset(int batch) { return 1000000000000LL * batch; }

/// Adds batch `space.plane()->batch` of the refined levels to the complete atlas at `path`: its
/// group with the batch's level, coordinates, fields (fill values) and progress tables, and the
/// cells of the level before that made it. Written to a copy that then replaces `path`: a stop or a failure leaves
/// the atlas as it was. Serial: call on one rank, with no other process writing the atlas.
void add_level(const std::string& path, const Job& job, const ScanSpace& space, const std::vector<refine::LatticeIndex>& refined_cells,
               const std::atomic<bool>* cancel = nullptr);

/// One computed tile, in the batch's structure-of-arrays layout.
struct TileResult {
  long long tile = -1;
  std::vector<double> y0;  ///< the initial states, [component][problem]
  BatchResult batch;
  double seconds = 0;  ///< compute time
  std::string backend;  ///< the backend that computed it (for the run log)
};

/// What a tile's done entry records once its fields are written.
struct TileDone {
  long long tile = -1;
  long long counts[atlas_status_columns] = {};  ///< problems per status code
  double seconds = 0;
  std::string backend;
};
TileDone summarize_tile(const TileResult& result);

/// Where and by what a tile was computed: kept per tile in /progress (tile_backend,
/// tile_build, tile_host) beside its done flag.
struct TileProvenance {
  std::string backend, build, host;
};

/// Widths of the fixed-length provenance strings (parallel HDF5 writes no variable-length data).
constexpr int provenance_backend_chars = 16, provenance_build_chars = 64, provenance_host_chars = 64;

/// The atlas opened by every rank for writing tiles. A tile is written in two steps: its fields
/// (write_fields), then, once they are durable (sync), its status counts, provenance and done
/// flag (mark_done). Independent I/O throughout.
class ParallelAtlas {
 public:
  /// The scan in `group` of the atlas: "" for level 0, level_group(k) for a refined level, whose
  /// tiles the run log numbers from `log_offset`.
  ParallelAtlas(const std::string& path, MPI_Comm comm, const Job& job, const ScanSpace& space, const std::string& group = "",
                long long log_offset = 0);
  ~ParallelAtlas();
  /// Writes the tile's fields.
  void write_fields(const TileResult& result);
  /// Makes every write of this process so far durable (fsync of the file: not collective).
  void sync();
  /// Writes the tile's status counts, provenance and then its done flag, then its timing to the
  /// run log.
  void mark_done(const TileDone& tile, int rank, const TileProvenance& provenance);
  /// Collective: every rank must call it.
  void close();

 private:
  struct Dataset {
    Field field;
    h5::Handle id;
    hid_t mem_type;
    std::vector<hsize_t> trailing;
    bool per_grid_point;
  };
  std::string path_;
  const Job& job_;
  const ScanSpace& space_;
  h5::Handle file_;
  std::vector<Dataset> fields_;
  h5::Handle done_, counts_, backend_, build_, host_;  ///< provenance: absent in older atlases
  int sync_fd_ = -1;
  long long log_offset_ = 0;
};

}  // namespace odeatlas

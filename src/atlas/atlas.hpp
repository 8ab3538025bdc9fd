// The atlas: one HDF5 file per scan. Rank 0 creates it (serially, under a temporary name,
// then renames it, so a killed creation never leaves a half-made atlas); every rank then
// writes its tiles into whole chunks with independent MPI-IO, and a tile's progress flag is
// written only after its data, so a killed run leaves a readable atlas that resumes exactly.
#pragma once

#include <mpi.h>

#include <string>
#include <vector>

#include "src/atlas/h5.hpp"
#include "src/backends/backend.hpp"
#include "src/job/job.hpp"
#include "src/scan/scan_space.hpp"

namespace odeatlas {

constexpr const char* atlas_format = "odeatlas-atlas-1";
constexpr int atlas_status_columns = 7;  ///< per-tile counts of status codes 0..6

/// What an existing file at an atlas path is.
struct AtlasIdentity {
  bool exists = false;
  bool is_atlas = false;
  std::string job_hash;
  std::string resolved_settings;  ///< empty in atlases made before it was stored
  std::string solver;             ///< the `solver` attribute
  std::string code_version;
  std::string problem;  ///< why it is not a usable atlas
};

/// Looks at `path` read-only, on one process; never modifies it.
AtlasIdentity inspect_atlas(const std::string& path);

/// Creates a complete, empty atlas for the job at `path` (replacing any file there only at
/// the final rename). Serial: call on one rank.
void create_atlas(const std::string& path, const Job& job, const ScanSpace& space);

/// The per-tile completion flags of an atlas (1 = done). Serial, read-only.
std::vector<unsigned char> read_tile_done(const std::string& path);

/// One computed tile, in the batch's structure-of-arrays layout.
struct TileResult {
  long long tile = -1;
  std::vector<double> y0;  ///< the initial states, [component][problem]
  BatchResult batch;
  double seconds = 0;  ///< compute time
  std::string backend;  ///< the backend that computed it (for the run log)
};

/// The atlas opened by every rank for writing tiles.
class ParallelAtlas {
 public:
  ParallelAtlas(const std::string& path, MPI_Comm comm, const Job& job, const ScanSpace& space);
  /// Writes the tile's fields, then its status counts, then its done flag (independent I/O),
  /// then its timing to the run log.
  void write_tile(const TileResult& result, int rank);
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
  h5::Handle done_, counts_;
};

}  // namespace odeatlas

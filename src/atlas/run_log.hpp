// The run log beside an atlas (ATLAS.h5.runlog): when each tile finished, on which rank, in
// how long. Kept out of the HDF5 file so that the atlas's datasets are a pure function of the
// job (bit-identical whatever the rank count or resume history); read by `odeatlas status`.
#pragma once

#include <map>
#include <string>

namespace odeatlas {

std::string run_log_path(const std::string& atlas_path);

struct TileTiming {
  double seconds = 0;      ///< compute time of the tile
  double finished_at = 0;  ///< Unix time its writing finished
  int rank = -1;
};

/// Appends one line with a single write (whole lines, also from several processes at once).
void append_tile_timing(const std::string& atlas_path, long long tile, const TileTiming& t);

/// The latest timing of every logged tile; empty when there is no log.
std::map<long long, TileTiming> read_tile_timings(const std::string& atlas_path);

/// Starts a new, empty log (a new atlas).
void reset_run_log(const std::string& atlas_path);

}  // namespace odeatlas

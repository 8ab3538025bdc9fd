// The run log beside an atlas (ATLAS.h5.runlog): when each tile finished, on which rank and
// backend, in how long. Kept out of the HDF5 file so that the atlas's datasets are a pure function of the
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
  std::string backend;  ///< "cpu", "cuda"; empty in logs written before it was recorded
};

/// Appends one line with a single write (whole lines, also from several processes at once).
void append_tile_timing(const std::string& atlas_path, long long tile, const TileTiming& t);

/// The latest timing of every logged tile; empty when there is no log.
std::map<long long, TileTiming> read_tile_timings(const std::string& atlas_path);

/// How many tiles each backend computed, "cpu 12 tiles, cuda 30 tiles" (by name; "unrecorded"
/// for tiles logged without one); empty for no tiles.
std::string tiles_per_backend(const std::map<long long, TileTiming>& timings);

/// Whether the tiles came from more than one backend (so agree to the solver's tolerance, not
/// bit for bit, with an atlas computed on one).
bool mixes_backends(const std::map<long long, TileTiming>& timings);

/// Starts a new, empty log (a new atlas).
void reset_run_log(const std::string& atlas_path);

}  // namespace odeatlas

// `odeatlas run JOB.toml --out ATLAS.h5`: a scan over all MPI ranks into one atlas, resumable.
#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace odeatlas {

/// Tiles one kernel holds on a GPU unless --kernel-tiles says otherwise. On an H100 32 ran the
/// paper campaign's early-stop sample 4.4x faster than one kernel a tile and its fixed-protocol
/// sample in 61 tiles 3.1x faster (4.6 s against 14.3 s), the (4, 3) slice in tiles of 4,096 3.9x
/// (2.2 s against 8.7 s) and in tiles of 65,536 within 7 %, every atlas the same bit for bit; a
/// stream of one tile runs one kernel a tile anyway (docs/performance.md, 2026-12-24).
constexpr int default_kernel_tiles = 32;

struct RunArguments {
  std::string job;
  std::string out;
  std::vector<std::string> sets;
  std::string backend = "auto";
  bool restart = false;
  std::string max_atlas_size;  ///< "" for none: only the free space limits a new atlas
  double progress_seconds = 10;
  /// On a GPU: tiles one kernel holds (cuda_tile_stream.hpp); 0: one kernel a tile; -1: the default
  /// (default_kernel_tiles on a GPU).
  int kernel_tiles = -1;
  int workers = 0;  ///< tiles in flight per rank, each on its own thread and backend (a GPU: its own stream); 0: 1 on the CPU, on a GPU 1 with kernel tiles, else 2
};

CLI::App* add_run_command(CLI::App& app, RunArguments& args);

/// Runs the scan (initialising and finalising MPI); returns the exit code: 0 complete,
/// 2 bad input (nothing written), 75 stopped by a signal (resumable), 1 other failures.
int run_scan(const RunArguments& args, const std::string& log_level);

}  // namespace odeatlas

// `odeatlas run JOB.toml --out ATLAS.h5`: a scan over all MPI ranks into one atlas, resumable.
#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace odeatlas {

struct RunArguments {
  std::string job;
  std::string out;
  std::vector<std::string> sets;
  std::string backend = "auto";
  bool restart = false;
  std::string max_atlas_size;  ///< "" for none: only the free space limits a new atlas
  double progress_seconds = 10;
  int kernel_tiles = 0;  ///< on a GPU: tiles one kernel holds (cuda_tile_stream.hpp); 0: one kernel a tile
  int workers = 0;  ///< tiles in flight per rank, each on its own thread and backend (a GPU: its own stream); 0: 2 on a GPU, 1 on the CPU
};

CLI::App* add_run_command(CLI::App& app, RunArguments& args);

/// Runs the scan (initialising and finalising MPI); returns the exit code: 0 complete,
/// 2 bad input (nothing written), 75 stopped by a signal (resumable), 1 other failures.
int run_scan(const RunArguments& args, const std::string& log_level);

}  // namespace odeatlas

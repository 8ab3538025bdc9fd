// `odeatlas bench JOB.toml ...`: fixed workloads (jobs/bench/) integrated as one batch each on a
// backend, checked against the CPU backend on a sample, optionally timed end to end as
// `odeatlas run` (atlas written), their FP64 rate counted on a GPU (--counters), and summarised
// in one table (docs/performance.md); a sample job's `[bench] projects` gets its full job's time
// projected.
#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace odeatlas {

struct BenchArguments {
  std::vector<std::string> jobs;
  std::vector<std::string> sets;  ///< --set overrides for every job
  std::string backend = "auto";
  long long check = 64;           ///< problems re-run on the CPU backend and compared (0: none)
  bool end_to_end = true;         ///< also time `odeatlas run` writing the atlas
  /// Count the FP64 operations of GPU kernels with the hardware counters (--counters). Off by
  /// default: the counted kernel runs many times slower (on an H100 a 9 ms kernel took 0.586 s),
  /// and an outside profiler such as Nsight Compute holds them.
  bool counters = false;
  int gpus = 8;  ///< a projection (a job's `[bench] projects`) also gives the time on this many devices
};

CLI::App* add_bench_command(CLI::App& app, BenchArguments& args);

/// Prints the table to standard output; returns 0, or 1 when a check against the CPU or an
/// end-to-end run failed.
int run_bench(const BenchArguments& args);

}  // namespace odeatlas

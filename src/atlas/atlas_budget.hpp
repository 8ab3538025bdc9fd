// What a scan will take before anything is created: the atlas's allocated size (every field is
// allocated at creation), the host memory of one rank, and the limits a job must stay within.
#pragma once

#include <string>

#include "src/job/job.hpp"
#include "src/job/job_limits.hpp"
#include "src/scan/scan_space.hpp"

namespace odeatlas {

struct AtlasBudget {
  double atlas_bytes = 0;        ///< the file once created: fields, chunk index, progress tables
  double rank_memory_bytes = 0;  ///< host memory one rank needs during the scan
  long long chunks = 0;          ///< chunks of all fields together
};

/// The budget of the job's atlas for ranks of `workers` tiles in flight each.
AtlasBudget atlas_budget(const Job& job, const ScanSpace& space, int workers);

/// Why the job cannot be scanned into a new atlas at `path`, "" when it can: the problem and
/// tile limits, `max_atlas_bytes` (0: none), the free space of the file system, and the memory
/// of `ranks_on_node` ranks against this host's available memory. Each reason names the numbers
/// and the limit.
std::string budget_problem(const Job& job, const ScanSpace& space, const AtlasBudget& budget, const std::string& path,
                           double max_atlas_bytes, int ranks_on_node);

/// A size given on the command line: bytes, or with a suffix k, M, G, T, P (powers of 1000) or
/// KiB, MiB, GiB, TiB (powers of 1024). InputError naming `option` when it is not one.
double parse_size(const std::string& text, const std::string& option);

}  // namespace odeatlas

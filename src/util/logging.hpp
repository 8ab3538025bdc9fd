// spdlog set-up: one stderr logger whose lines carry the MPI rank.
#pragma once

#include <string>

namespace odeatlas {

/// The rank from the launcher's environment (Open MPI, PMI, SLURM); 0 for a plain process.
int launcher_rank();

/// Installs the default logger; `level` is an spdlog level name (trace ... off).
void init_logging(int rank, const std::string& level);

}  // namespace odeatlas

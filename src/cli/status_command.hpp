// `odeatlas status ATLAS.h5`: how far a scan is, what its problems did, how fast it went.
#pragma once

#include <ostream>
#include <string>

namespace odeatlas {

/// Prints the summary (with `per_rank`, a line per rank of the run log: tiles, problems, tile
/// compute time); InputError for a missing, damaged or foreign file.
void print_status(const std::string& path, std::ostream& out, bool per_rank = false);

}  // namespace odeatlas

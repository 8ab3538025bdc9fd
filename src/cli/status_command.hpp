// `odeatlas status ATLAS.h5`: how far a scan is, what its problems did, how fast it went.
#pragma once

#include <ostream>
#include <string>

namespace odeatlas {

/// Prints the summary (with `per_rank`, a line per rank of the run log: tiles, problems, tile
/// compute time; with `verify`, every done tile's status values are read and checked against its
/// counts); who writes it now (its lock); InputError for a missing, damaged or foreign file,
/// judged by check_atlas as `odeatlas run` judges it.
void print_status(const std::string& path, std::ostream& out, bool per_rank = false, bool verify = false);

}  // namespace odeatlas

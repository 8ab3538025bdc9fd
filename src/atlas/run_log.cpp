// The run log beside an atlas.
#include "src/atlas/run_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

namespace odeatlas {

std::string run_log_path(const std::string& atlas_path) { return atlas_path + ".runlog"; }

void append_tile_timing(const std::string& atlas_path, long long tile, const TileTiming& t) {
  char line[200];
  const int n = std::snprintf(line, sizeof line, "tile %lld rank %d seconds %.6f finished %.6f backend %.32s\n", tile,
                              t.rank, t.seconds, t.finished_at, t.backend.empty() ? "unrecorded" : t.backend.c_str());
  const int fd = ::open(run_log_path(atlas_path).c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) return;  // the log is informative only; the atlas is what counts
  [[maybe_unused]] const ssize_t w = ::write(fd, line, static_cast<std::size_t>(n));
  ::close(fd);
}

std::map<long long, TileTiming> read_tile_timings(const std::string& atlas_path) {
  std::map<long long, TileTiming> out;
  std::ifstream in(run_log_path(atlas_path));
  for (std::string line; std::getline(in, line);) {
    std::istringstream s(line);
    std::string k1, k2, k3, k4;
    long long tile;
    TileTiming t;
    if (!(s >> k1 >> tile >> k2 >> t.rank >> k3 >> t.seconds >> k4 >> t.finished_at) || k1 != "tile") continue;
    std::string k5;
    if (s >> k5 >> t.backend && k5 != "backend") t.backend.clear();
    out[tile] = t;
  }
  return out;
}

namespace {
std::map<std::string, long long> count_backends(const std::map<long long, TileTiming>& timings) {
  std::map<std::string, long long> n;
  for (const auto& kv : timings) ++n[kv.second.backend.empty() ? "unrecorded" : kv.second.backend];
  return n;
}
}  // namespace

std::string tiles_per_backend(const std::map<long long, TileTiming>& timings) {
  std::string out;
  for (const auto& [name, tiles] : count_backends(timings))
    out += (out.empty() ? "" : ", ") + name + " " + std::to_string(tiles) + (tiles == 1 ? " tile" : " tiles");
  return out;
}

bool mixes_backends(const std::map<long long, TileTiming>& timings) { return count_backends(timings).size() > 1; }

void reset_run_log(const std::string& atlas_path) { std::remove(run_log_path(atlas_path).c_str()); }

}  // namespace odeatlas

// `odeatlas status ATLAS.h5`: reads only the atlas's attributes and its progress tables.
#include "src/cli/status_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>

#include "kernels/status.hpp"
#include "src/atlas/atlas.hpp"
#include "src/atlas/rank_load.hpp"
#include "src/atlas/run_log.hpp"
#include "src/util/build_info.hpp"
#include "src/util/errors.hpp"

namespace odeatlas {

void print_status(const std::string& path, std::ostream& out, bool per_rank) {
  setenv("HDF5_USE_FILE_LOCKING", "FALSE", 0);  // read while a scan writes
  const AtlasIdentity id = inspect_atlas(path);
  if (!id.exists) throw InputError(path + ": no such file");
  if (!id.is_atlas) throw InputError(id.problem);
  try {
    h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open " + path);
    const auto done = h5::read_all<unsigned char>(file, "/progress/tile_done", H5T_NATIVE_UCHAR);
    const auto timings = read_tile_timings(path);
    const auto counts = h5::read_all<long long>(file, "/progress/tile_status_counts", H5T_NATIVE_LLONG);
    const long long problems = h5::read_long_attribute(file, "problem_count");
    const long long tiles = h5::read_long_attribute(file, "tile_count");
    if (static_cast<long long>(done.size()) != tiles || counts.size() != done.size() * atlas_status_columns)
      throw InputError(path + ": the progress tables do not match the atlas (damaged?)");
    h5::Handle status(H5Dopen2(file, "/status", H5P_DEFAULT), "open /status");
    h5::Handle space(H5Dget_space(status), "dataspace");
    std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);

    long long tiles_done = 0, problems_done = 0, per_status[atlas_status_columns] = {};
    double compute = 0, first = HUGE_VAL, last = -HUGE_VAL;
    long long timed = 0;
    std::map<int, RankLoad> by_rank;  // the done tiles of the run log, summed per rank
    for (std::size_t t = 0; t < done.size(); ++t) {
      if (!done[t]) continue;
      ++tiles_done;
      long long tile_problems = 0;
      for (int s = 0; s < atlas_status_columns; ++s) {
        per_status[s] += counts[t * atlas_status_columns + static_cast<std::size_t>(s)];
        tile_problems += counts[t * atlas_status_columns + static_cast<std::size_t>(s)];
      }
      problems_done += tile_problems;
      const auto it = timings.find(static_cast<long long>(t));
      if (it == timings.end()) continue;
      ++timed;
      RankLoad& load = by_rank[it->second.rank];
      load.rank = it->second.rank;
      ++load.tiles;
      load.problems += tile_problems;
      load.compute_seconds += it->second.seconds;
      compute += it->second.seconds;
      first = std::min(first, it->second.finished_at - it->second.seconds);
      last = std::max(last, it->second.finished_at);
    }
    std::string shape;
    for (hsize_t d : dims) shape += (shape.empty() ? "" : " x ") + std::to_string(d);
    out << fmt::format("atlas:      {}\n", path);
    out << fmt::format("job:        {} (hash {}), model {}\n", h5::read_string_attribute(file, "job_source"), id.job_hash,
                       h5::read_string_attribute(file, "model"));
    if (!id.code_version.empty())
      out << fmt::format("begun by:   {}\n", build_name(id.code_version));
    out << fmt::format("problems:   {} of {} done ({})\n", problems_done, problems, shape);
    out << fmt::format("tiles:      {} of {} done ({:.1f}%)\n", tiles_done, tiles, tiles ? 100.0 * tiles_done / tiles : 100.0);
    std::string st;
    for (int s = 0; s < atlas_status_columns; ++s)
      if (per_status[s]) st += fmt::format("{}{} {}", st.empty() ? "" : ", ", status_name(static_cast<Status>(s)), per_status[s]);
    out << fmt::format("statuses:   {}\n", st.empty() ? "none yet" : st);
    if (timed > 0) {
      const double elapsed = std::max(last - first, 1e-9);
      const double rate = problems_done / elapsed;
      out << fmt::format("elapsed:    {:.3g} s from the first tile to the last ({:.3g} s of tile compute; {})\n", elapsed,
                         compute, run_log_path(path));
      out << fmt::format("throughput: {:.4g} problems/s\n", rate);
      std::vector<RankLoad> loads;
      for (const auto& [rank, load] : by_rank) loads.push_back(load);
      out << fmt::format("ranks:      {}\n", load_summary(loads));
      std::map<long long, TileTiming> done_timings;
      for (const auto& [tile, timing] : timings)
        if (tile >= 0 && tile < tiles && done[static_cast<std::size_t>(tile)]) done_timings[tile] = timing;
      out << fmt::format("backends:   {}{}\n", tiles_per_backend(done_timings),
                         mixes_backends(done_timings) ? " (mixed: these tiles agree to the solver's tolerance, not bit for bit)" : "");
      if (per_rank) out << load_table(loads) << "\n";
      if (tiles_done < tiles)
        out << fmt::format("ETA:        {:.3g} s at that rate ({} problems left)\n", (problems - problems_done) / rate,
                           problems - problems_done);
    }
    out << fmt::format("state:      {}\n", tiles_done == tiles ? "complete" : "incomplete: `odeatlas run` on it resumes");
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const InputError*>(&e)) throw;
    throw InputError(path + ": cannot read the atlas (damaged?): " + e.what());
  }
}

}  // namespace odeatlas

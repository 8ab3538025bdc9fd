// `odeatlas status ATLAS.h5`: reads only the atlas's attributes and its progress tables.
#include "src/cli/status_command.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <chrono>
#include <filesystem>
#include <map>
#include <sstream>

#include "kernels/status.hpp"
#include "src/atlas/atlas.hpp"
#include "src/atlas/atlas_check.hpp"
#include "src/atlas/atlas_journal.hpp"
#include "src/atlas/atlas_lock.hpp"
#include "src/atlas/rank_load.hpp"
#include "src/atlas/run_log.hpp"
#include "src/cli/level_status.hpp"
#include "src/model_catalog.hpp"
#include "src/util/build_info.hpp"
#include "src/util/clock.hpp"
#include "src/util/disk_space.hpp"
#include "src/util/errors.hpp"

namespace odeatlas {

namespace {

/// The atlas's model as a person reads it: a built-in's name, or a run-time model's with the
/// model file or the [model] table it came from (the job keeps its source: src/job/job_parser.cpp).
std::string model_provenance(const std::string& model, const std::string& job_text) {
  if (model_display_name(model) == model) return model;  // a built-in
  std::string origin = "a model file";
  try {
    const toml::table job = toml::parse(job_text);
    if (auto o = job["model_origin"].value<std::string>()) origin = "the model file " + *o;
    if (job["model"].is_table()) origin = "the equations of the job's [model] table";
  } catch (const std::exception&) {
  }
  return fmt::format("{} (from {}, compiled at run time; its source is in the atlas's job_text, key {})", model_display_name(model),
                     origin, model.substr(model_display_name(model).size() + 1));
}

}  // namespace

namespace {

/// Who writes the atlas now, from its lock; leftovers of creations that did not finish are
/// removed when no live run holds the lock (a live one may be creating right now).
std::string writer_line(const std::string& path, std::ostream& out) {
  const LockState lock = inspect_lock(path);
  const bool live = lock.present && !lock.stale;
  if (journal_pending(path)) {
    if (live) {
      out << fmt::format("adding:     a batch, in place ({})\n", journal_path(path));
    } else {
      // Under the atlas's lock, so that no run starting now meets it half done.
      try {
        const std::unique_ptr<AtlasLock> held = AtlasLock::acquire(path);
        const long long restored = roll_back(path);
        if (restored >= 0)
          out << fmt::format("rolled back: a batch addition that did not finish ({} of old bytes restored): the atlas is as it "
                             "was before it\n", format_bytes(static_cast<double>(restored)));
      } catch (const InputError&) {
        // a run took the lock just now: it rolls the change back itself
      }
    }
  }
  for (const std::string& f : leftover_creations(path)) {
    std::error_code ec;
    const double bytes = static_cast<double>(std::filesystem::file_size(f, ec));
    if (live) out << fmt::format("creating:   {} ({} so far)\n", f, format_bytes(ec ? 0.0 : bytes));
    else if (std::remove(f.c_str()) == 0)
      out << fmt::format("removed:    {} ({}), left by a creation that did not finish\n", f, format_bytes(ec ? 0.0 : bytes));
  }
  if (!lock.present) return "none";
  if (!lock.readable && !lock.stale) return "unknown: " + lock_path(path) + " names no holder";
  if (lock.stale)
    return fmt::format("none (a stale lock of {}: {}; the next run replaces it)", lock.readable ? lock.holder.describe() : "no holder",
                       lock.why_stale);
  return fmt::format("{} (heartbeat {:.0f} s ago)", lock.holder.describe(), lock.heartbeat_age);
}

}  // namespace

void print_status(const std::string& path, std::ostream& out, bool per_rank, bool verify) {
  setenv("HDF5_USE_FILE_LOCKING", "FALSE", 0);  // read while a scan writes
  std::ostringstream notes;
  const std::string writer = writer_line(path, notes);
  out << notes.str();  // what was found and removed, also when the atlas itself is missing
  const AtlasIdentity id = inspect_atlas(path);
  if (!id.exists)
    throw InputError(path + ": no such file" + (writer.rfind("none", 0) == 0 ? "" : " (a run is creating it: " + writer + ")"));
  if (!id.is_atlas) throw InputError(id.problem);
  AtlasCheck check;
  const auto verify_start = std::chrono::steady_clock::now();
  try {
    check = check_atlas(path, verify);
  } catch (const std::runtime_error& e) {
    throw InputError(path + ": cannot read the atlas (damaged?): " + e.what());
  }
  if (!check.damage.empty()) throw InputError(path + " is damaged: " + check.damage);
  const double verify_seconds = seconds_since(verify_start);
  try {
    h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open " + path);
    const std::vector<unsigned char>& done = check.complete;  // as the check read them
    const std::vector<long long>& counts = check.counts;
    const auto timings = read_tile_timings(path);
    const long long problems = check.problems, tiles = check.tiles;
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
                       model_provenance(h5::read_string_attribute(file, "model"), id.job_text));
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
    const LevelStatus levels = level_status(path, check.job, verify);
    out << levels.lines;
    out << fmt::format("writer:     {}\n", writer);
    if (verify)
      out << fmt::format("verified:   the status values of {} done tile(s) read in {:.3g} s\n", check.tiles_done, verify_seconds);
    const long long unfinished = static_cast<long long>(check.unfinished_done.size());
    if (unfinished)
      out << fmt::format("unfinished: {} tile(s) marked done hold no complete results ({}); `odeatlas run` computes them again\n",
                         unfinished, check.first_unfinished);
    out << fmt::format("state:      {}\n", tiles_done == tiles && !unfinished && levels.complete ? "complete" : "incomplete: `odeatlas run` on it resumes");
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const InputError*>(&e)) throw;
    throw InputError(path + ": cannot read the atlas (damaged?): " + e.what());
  }
}

}  // namespace odeatlas

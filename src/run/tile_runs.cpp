// One part of a run over the ranks (see tile_runs.hpp).
#include "src/run/tile_runs.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <thread>

#include "kernels/status.hpp"
#include "src/atlas/atlas.hpp"
#include "src/atlas/rank_load.hpp"
#include "src/atlas/run_log.hpp"
#include "src/run/signals.hpp"
#include "src/run/tile_scheduler.hpp"
#include "src/run/tile_writer.hpp"
#include "src/scan/batch_request.hpp"
#include "src/util/build_info.hpp"
#include "src/util/clock.hpp"
#include "src/util/host_name.hpp"

namespace odeatlas {
namespace {

/// What one worker did.
struct WorkerTally {
  long long tiles = 0, problems = 0, abandoned = 0;
  double compute_seconds = 0;
  std::string failure;
};

/// One worker's tiles as a stream for its backend: taken from the scheduler, filled, and
/// queued for the writer as they are computed, until none is left, a stop is asked for, or
/// something fails. A backend may hold several at once (Backend::run_stream).
class TileStream final : public BatchStream {
 public:
  TileStream(Backend& backend, TileScheduler& scheduler, TileWriter& writer, const Job& job, const ScanSpace& space,
             long long pending, WorkerTally& tally)
      : backend_(backend), scheduler_(scheduler), writer_(writer), job_(job), space_(space), pending_(pending), tally_(tally) {}

  /// Tile 0's: every other box is the same tile shape cut at the grid's far edges.
  long long largest_batch() const override { return space_.tile_box(0).size(); }

  long long batch_count() const override { return pending_; }

  bool next(BatchRequest& rq, long long& tag) override {
    if (asked_last_) return false;
    const bool stopping = stop_requested().load();
    const long long tile = scheduler_.next(finished_, stopping);
    finished_ = 0;
    if (tile < 0 || stopping) {
      asked_last_ = true;
      return false;
    }
    const auto filling = std::chrono::steady_clock::now();
    rq = batch_request(job_);
    rq.cancel = &stop_requested();
    space_.fill(space_.tile_problems(tile), rq);
    spdlog::debug("tile {}: {} problems set up in {:.3f} s", tile, rq.count, seconds_since(filling));
    tag = tile;
    return true;
  }

  void done(long long tile, BatchRequest&& rq, BatchResult&& batch, double seconds) override {
    spdlog::debug("tile {}: {} problems computed in {:.3f} s (kernel {:.3f} s)", tile, rq.count, seconds, batch.kernel_seconds);
    if (stop_requested().load()) {  // possibly cut short: recomputed on resume
      ++tally_.abandoned;
      return;
    }
    finished_ += rq.count;
    if (asked_last_) {  // no next() to carry the count: tiles finishing after the last was handed out
      scheduler_.progress(finished_);
      finished_ = 0;
    }
    ++tally_.tiles;
    tally_.problems += rq.count;
    tally_.compute_seconds += seconds;
    TileResult result;
    result.tile = tile;
    result.seconds = seconds;
    result.backend = backend_.name();
    result.batch = std::move(batch);
    result.y0 = std::move(rq.y0);
    writer_.push(std::move(result));
  }

  /// Tells the scheduler this worker takes no more tiles, unless next() already has.
  void stop() {
    if (asked_last_) return;
    asked_last_ = true;
    scheduler_.next(0, true);
  }

 private:
  Backend& backend_;
  TileScheduler& scheduler_;
  TileWriter& writer_;
  const Job& job_;
  const ScanSpace& space_;
  long long pending_;  ///< the run's tiles still to compute (over all ranks)
  WorkerTally& tally_;
  long long finished_ = 0;   ///< problems computed since the scheduler was last asked
  bool asked_last_ = false;  ///< the scheduler has been told this worker takes no more
};

/// One worker: its backend computes the tiles of a TileStream.
void compute_tiles(Backend& backend, TileScheduler& scheduler, TileWriter& writer, const Job& job,
                   const ScanSpace& space, long long pending, WorkerTally& tally) {
  TileStream stream(backend, scheduler, writer, job, space, pending, tally);
  try {
    backend.run_stream(stream);
    stream.stop();
  } catch (const std::exception& e) {
    tally.failure = e.what();
    stop_requested() = true;
    stream.stop();
  }
}

/// Every rank's load, on rank 0 (empty elsewhere).
std::vector<RankLoad> gather_loads(const RankLoad& mine, const Ranks& r) {
  const long long counts[2] = {mine.tiles, mine.problems};
  std::vector<long long> all_counts(r.rank == 0 ? 2 * static_cast<std::size_t>(r.size) : 0);
  std::vector<double> all_seconds(r.rank == 0 ? static_cast<std::size_t>(r.size) : 0);
  MPI_Gather(counts, 2, MPI_LONG_LONG, all_counts.data(), 2, MPI_LONG_LONG, 0, r.world);
  MPI_Gather(&mine.compute_seconds, 1, MPI_DOUBLE, all_seconds.data(), 1, MPI_DOUBLE, 0, r.world);
  std::vector<RankLoad> out(all_seconds.size());
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = RankLoad{static_cast<int>(i), all_counts[2 * i], all_counts[2 * i + 1], all_seconds[i]};
  return out;
}

}  // namespace

int run_tiles(const RunArguments& a, const Ranks& r, const Job& job, const ScanSpace& space, const std::vector<unsigned char>& done,
              std::vector<std::unique_ptr<Backend>>& backends, const ScanPart& part) {
  const std::string what = part.name.empty() ? a.out : a.out + " " + part.name;
  std::vector<long long> pending, sizes;
  for (long long t = 0; t < space.tile_count(); ++t)
    if (!done[static_cast<std::size_t>(t)]) {
      pending.push_back(t);
      sizes.push_back(space.tile_box(t).size());
    }
  if (pending.empty()) {  // a refined batch verified on the way to the next: one line at debug level
    if (r.rank == 0) spdlog::log(part.name.empty() ? spdlog::level::info : spdlog::level::debug, "{} is complete; nothing to do", what);
    return 0;
  }
  if (r.rank == 0 && part.resumed)
    spdlog::info("resuming {}: {} of {} tiles done, {} to go", what, space.tile_count() - static_cast<long long>(pending.size()),
                 space.tile_count(), pending.size());
  spdlog::debug("backend {} on rank {} (local rank {} of {}), {} worker(s)", backends.front()->name(), r.rank, r.local_rank,
                r.local_size, backends.size());

  const auto start = std::chrono::steady_clock::now();
  ParallelAtlas atlas(a.out, r.world, job, space, part.group, part.log_offset);
  long long abandoned = 0, written = 0;
  RankLoad my_load;
  my_load.rank = r.rank;
  long long counts[atlas_status_columns] = {};
  std::string failure;
  {
    TileScheduler scheduler(r.world, pending, sizes, a.progress_seconds);
    TileWriter writer(atlas, r.rank, TileProvenance{backends.front()->name(), build_name(build_description()), host_name()});
    std::vector<WorkerTally> tallies(backends.size());
    std::vector<std::thread> workers;
    for (std::size_t w = 1; w < backends.size(); ++w)
      workers.emplace_back(compute_tiles, std::ref(*backends[w]), std::ref(scheduler), std::ref(writer), std::cref(job),
                           std::cref(space), static_cast<long long>(pending.size()), std::ref(tallies[w]));
    compute_tiles(*backends[0], scheduler, writer, job, space, static_cast<long long>(pending.size()), tallies[0]);
    for (std::thread& t : workers) t.join();
    for (const WorkerTally& t : tallies) {
      abandoned += t.abandoned;
      my_load.tiles += t.tiles;
      my_load.problems += t.problems;
      my_load.compute_seconds += t.compute_seconds;
      if (failure.empty()) failure = t.failure;
    }
    try {
      writer.finish();
    } catch (const std::exception& e) {
      if (failure.empty()) failure = e.what();
    }
    written = writer.tiles_written();
    spdlog::debug("{} sync(s) of the atlas before its done flags took {:.3f} s", writer.syncs(), writer.sync_seconds());
    for (int s = 0; s < atlas_status_columns; ++s) counts[s] = writer.status_counts()[s];
    scheduler.finish();
  }
  const auto phase = std::chrono::steady_clock::now();
  atlas.close();
  spdlog::debug("atlas closed in {:.3f} s", seconds_since(phase));

  long long totals[3 + atlas_status_columns] = {written, my_load.problems, abandoned};
  for (int s = 0; s < atlas_status_columns; ++s) totals[3 + s] = counts[s];
  long long sums[3 + atlas_status_columns];
  MPI_Allreduce(totals, sums, 3 + atlas_status_columns, MPI_LONG_LONG, MPI_SUM, r.world);
  int local_flags[2] = {stop_requested().load() ? 1 : 0, failure.empty() ? 0 : 1}, flags[2];
  MPI_Allreduce(local_flags, flags, 2, MPI_INT, MPI_MAX, r.world);
  if (!failure.empty()) spdlog::error("{}", failure);
  const std::vector<RankLoad> loads = gather_loads(my_load, r);
  const double seconds = seconds_since(start);
  const bool complete = sums[0] == static_cast<long long>(pending.size());
  if (r.rank == 0) {
    std::string status_text;
    for (int s = 0; s < atlas_status_columns; ++s)
      if (sums[3 + s]) status_text += fmt::format("{}{} {}", status_text.empty() ? "" : ", ", status_name(static_cast<Status>(s)), sums[3 + s]);
    spdlog::info("{}: {} tiles ({} problems) in {:.3g} s on {} rank(s), {:.4g} problems/s; {}{}",
                 (part.name.empty() ? std::string("scan") : part.name) + (complete ? " complete" : flags[1] ? " FAILED" : " interrupted"), sums[0], sums[1], seconds,
                 r.size, seconds > 0 ? sums[1] / seconds : 0.0, status_text.empty() ? "no problems" : status_text,
                 complete ? "" : fmt::format("; {} tiles left, run again to resume", static_cast<long long>(pending.size()) - sums[0]));
    if (r.size > 1) spdlog::info("load: {}", load_summary(loads));
    spdlog::debug("load per rank:\n{}", load_table(loads));
    const auto timings = read_tile_timings(a.out);
    if (mixes_backends(timings))
      spdlog::warn("{} holds tiles computed on more than one backend ({}): they agree to the solver's tolerance, not bit "
                   "for bit (odeatlas status lists them)", a.out, tiles_per_backend(timings));
  }
  if (complete) return 0;
  if (flags[1]) return 1;
  return exit_interrupted;
}

}  // namespace odeatlas

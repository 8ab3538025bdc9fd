// The refined levels of a run (see level_runs.hpp).
#include "src/run/level_runs.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <optional>

#include "src/atlas/atlas.hpp"
#include "src/atlas/atlas_check.hpp"
#include "src/atlas/h5.hpp"
#include "src/refine/atlas_levels.hpp"
#include "src/run/signals.hpp"
#include "src/run/tile_runs.hpp"
#include "src/util/errors.hpp"

namespace odeatlas {
namespace {

/// What rank 0 decided about one batch.
struct BatchDecision {
  enum Action : int { run = 0, stop = 1, refuse = 2, stopped = 3 } action = run;
  std::string message;
  refine::NextBatch next;
  LevelPlane plane;
  std::vector<unsigned char> done;
  bool resumed = false;
};

/// Whether the atlas's levels were made over the axes and with the factor the job asks for.
std::string refinement_mismatch(const refine::StoredRefinement& s, const Job& job) {
  const std::string a = job.axes[static_cast<std::size_t>(job.refine.axis_a)].label, b = job.axes[static_cast<std::size_t>(job.refine.axis_b)].label;
  if (s.axes != std::vector<std::string>{a, b})
    return fmt::format("refine.axes: its levels refine {} and {}, the job {} and {}", s.axes.size() == 2 ? s.axes[0] : "?",
                       s.axes.size() == 2 ? s.axes[1] : "?", a, b);
  if (s.factor != job.refine.factor) return fmt::format("refine.factor: its levels have {}, the job {}", s.factor, job.refine.factor);
  return "";
}

/// Rank 0's refinement so far: the batches computed, their driving values, their marks; and
/// what the atlas held when the run began.
struct Refinement {
  refine::Levels levels;
  refine::DriverValues values;
  refine::Marker marker;
  int stored = 0;        ///< batches the atlas held (verified, then resumed, one by one)
  std::string mismatch;  ///< how they were made otherwise than the job asks ("": as it asks)

  Refinement(const Job& job, const std::string& path)
      : levels(job.axes[static_cast<std::size_t>(job.refine.axis_a)].size(), job.axes[static_cast<std::size_t>(job.refine.axis_b)].size(),
               job.refine.factor),
        values(job),
        marker(refine::mark_rules(job)) {
    h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open " + path);
    stored = refine::stored_batches(file);
    if (stored > 0) mismatch = refinement_mismatch(refine::stored_refinement(file), job);
  }

  /// Takes in batch `batch` (0: level 0; the batch `next` makes), complete in the atlas at `path`.
  void take(const std::string& path, int batch, const refine::NextBatch* next) {
    if (next) levels.add(next->level, next->cells);
    h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open " + path);
    values.read(file, levels, batch);
    marker.take(levels, batch, [this](std::size_t rule, const refine::PointAt& at, long long slice) { return values(rule, at, slice); });
  }
};

BatchDecision decide_batch(const RunArguments& a, const Job& job, int batch, const Refinement& state, long long& problems_so_far) {
  BatchDecision d;
  const auto refuse = [&](const std::string& why) {
    d.action = BatchDecision::refuse;
    d.message = why + "; --restart replaces the atlas (its results are lost), or choose another --out";
    return d;
  };
  if (!state.mismatch.empty()) return refuse(a.out + " holds refined levels made otherwise (" + state.mismatch + ")");
  const refine::Levels& levels = state.levels;
  const std::optional<refine::NextBatch> next = state.marker.next(levels);
  if (!next) {
    d.action = BatchDecision::stop;
    d.message = levels.batch_count() == 0 ? "refinement complete: the [refine] rules mark no cell of level 0"
                                          : fmt::format("refinement complete after {} batches: the [refine] rules mark no more cells",
                                                        levels.batch_count());
    return d;
  }
  d.next = *next;
  d.plane = refine::next_plane(job, levels, *next);
  const ScanSpace space(job, d.plane);
  if (batch <= state.stored) {  // the atlas's own: verified against what the marks make, then resumed
    {
      h5::Handle file(H5Fopen(a.out.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open " + a.out);
      const int level = refine::stored_level(file, batch);
      const std::vector<refine::LatticeIndex> made_from = refine::stored_refined_cells(file, batch);
      if (level != next->level || made_from != next->cells)
        return refuse(fmt::format("{}: batch {} was made from {} cells of level {}, but the [refine] rules now mark {} cells of level {} "
                                  "(the rules changed?)", a.out, batch, made_from.size(), level - 1, next->cells.size(), next->level - 1));
      if (refine::stored_plane(file, job, batch).points != d.plane.points)
        return refuse(fmt::format("{}: the points of batch {} are not those its cells make", a.out, batch));
    }
    const AtlasCheck check = check_level(a.out, job, space, true);
    if (!check.damage.empty()) return refuse(fmt::format("{} is damaged: batch {}: {}", a.out, batch, check.damage));
    d.done = check.complete;
    d.resumed = true;
    problems_so_far += space.problem_count();
    return d;
  }
  const long long added = space.problem_count();
  if (job.refine.max_problems > 0 && problems_so_far + added > job.refine.max_problems) {
    d.action = BatchDecision::stop;
    d.message = fmt::format("refinement stopped before batch {} (level {}): its {} problems would make {} in all, above "
                            "refine.max_problems = {}", batch, next->level, added, problems_so_far + added, job.refine.max_problems);
    return d;
  }
  try {
    add_level(a.out, job, space, next->cells, &stop_requested());
  } catch (const CreationStopped&) {
    d.action = BatchDecision::stopped;
    return d;
  }
  spdlog::info("{}: batch {} added: {} cells of level {} marked, {} new points of level {}, {} problems in {} tiles", a.out, batch,
               next->cells.size(), next->level - 1, d.plane.points.size(), next->level, added, space.tile_count());
  problems_so_far += added;
  d.done.assign(static_cast<std::size_t>(space.tile_count()), 0);
  return d;
}

}  // namespace

int run_levels(const RunArguments& a, const Ranks& r, const Job& job, std::vector<std::unique_ptr<Backend>>& backends) {
  long long problems_so_far = ScanSpace(job).problem_count();
  std::optional<Refinement> state;             // rank 0's
  std::optional<refine::NextBatch> computed;   // rank 0's: the batch just computed, to take in
  for (int batch = 1;; ++batch) {
    BatchDecision d;
    if (r.rank == 0) {
      try {
        if (!state) {
          state.emplace(job, a.out);
          state->take(a.out, 0, nullptr);
        }
        if (computed) {
          state->take(a.out, batch - 1, &*computed);
          computed.reset();
        }
        d = decide_batch(a, job, batch, *state, problems_so_far);
      } catch (const InputError& e) {
        d.action = BatchDecision::refuse;
        d.message = e.what();
      } catch (const std::exception& e) {
        d.action = BatchDecision::refuse;
        d.message = fmt::format("{}: batch {} of the refined levels: {}", a.out, batch, e.what());
      }
    }
    int action = d.action;
    MPI_Bcast(&action, 1, MPI_INT, 0, r.world);
    broadcast_string(d.message, r.world);
    if (action == BatchDecision::refuse) throw InputError(d.message);
    if (action == BatchDecision::stopped) {
      if (r.rank == 0) spdlog::info("stopped while adding batch {} to {}: the atlas is as it was (run again to go on)", batch, a.out);
      return exit_interrupted;
    }
    if (action == BatchDecision::stop) {
      if (r.rank == 0) spdlog::info("{}: {}", a.out, d.message);
      return 0;
    }
    std::vector<long long> lattice{d.plane.level};
    for (const refine::LatticeIndex& q : d.plane.points) {
      lattice.push_back(q.i);
      lattice.push_back(q.j);
    }
    broadcast_longs(lattice, r.world);
    broadcast_bytes(d.done, r.world);
    int resumed = d.resumed;
    MPI_Bcast(&resumed, 1, MPI_INT, 0, r.world);
    std::vector<refine::LatticeIndex> points;
    for (std::size_t k = 1; k + 1 < lattice.size(); k += 2) points.push_back({lattice[k], lattice[k + 1]});
    const int level = static_cast<int>(lattice[0]);
    d.plane = refine::job_plane(job, level, batch, std::move(points));
    const ScanSpace space(job, d.plane);
    const int code = run_tiles(a, r, job, space, d.done, backends,
                               ScanPart{level_group(batch), level_log_offset(batch),
                                        fmt::format("level {} (batch {})", level, batch), resumed != 0});
    if (code != 0) return code;
    if (r.rank == 0) computed = d.next;
  }
}

}  // namespace odeatlas

// The refined levels of a run (see level_runs.hpp).
#include "src/run/level_runs.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "src/atlas/atlas.hpp"
#include "src/atlas/atlas_check.hpp"
#include "src/atlas/h5.hpp"
#include "src/refine/atlas_levels.hpp"
#include "src/run/signals.hpp"
#include "src/run/tile_runs.hpp"
#include "src/util/errors.hpp"

namespace odeatlas {
namespace {

/// What rank 0 decided about one level.
struct LevelDecision {
  enum Action : int { run = 0, stop = 1, refuse = 2, stopped = 3 } action = run;
  std::string message;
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

LevelDecision decide_level(const RunArguments& a, const Job& job, int level, long long& problems_so_far) {
  LevelDecision d;
  const auto refuse = [&](const std::string& why) {
    d.action = LevelDecision::refuse;
    d.message = why + "; --restart replaces the atlas (its results are lost), or choose another --out";
    return d;
  };
  std::vector<refine::LatticeIndex> marked;
  int stored = 0;
  {
    h5::Handle file(H5Fopen(a.out.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open " + a.out);
    stored = refine::stored_levels(file);
    if (stored > 0)
      if (const std::string m = refinement_mismatch(refine::stored_refinement(file), job); !m.empty())
        return refuse(a.out + " holds refined levels made otherwise (" + m + ")");
    const refine::Levels levels = refine::stored_levels(file, job, level - 1);
    marked = refine::marked_cells_of(file, job, levels);
    if (level <= stored) {
      const std::vector<refine::LatticeIndex> made_from = refine::stored_refined_cells(file, level);
      if (made_from != marked)
        return refuse(fmt::format("{}: level {} was made from {} cells of level {}, but the [refine] rules now mark {} (the rules "
                                  "changed?)", a.out, level, made_from.size(), level - 1, marked.size()));
      d.plane = refine::stored_plane(file, job, level);
      if (d.plane.points != refine::next_plane(job, levels, marked).points)
        return refuse(fmt::format("{}: the points of level {} are not those its cells make", a.out, level));
    } else {
      if (marked.empty()) {
        d.action = LevelDecision::stop;
        d.message = fmt::format("refinement complete: the [refine] rules mark no cell of level {}", level - 1);
        return d;
      }
      d.plane = refine::next_plane(job, levels, marked);
    }
  }
  const ScanSpace space(job, d.plane);
  if (level <= stored) {
    const AtlasCheck check = check_level(a.out, job, space, true);
    if (!check.damage.empty()) return refuse(fmt::format("{} is damaged: level {}: {}", a.out, level, check.damage));
    d.done = check.complete;
    d.resumed = true;
    problems_so_far += space.problem_count();
    return d;
  }
  const long long added = space.problem_count();
  if (job.refine.max_problems > 0 && problems_so_far + added > job.refine.max_problems) {
    d.action = LevelDecision::stop;
    d.message = fmt::format("refinement stopped before level {}: its {} problems would make {} in all, above refine.max_problems = {}",
                            level, added, problems_so_far + added, job.refine.max_problems);
    return d;
  }
  try {
    add_level(a.out, job, space, marked, &stop_requested());
  } catch (const CreationStopped&) {
    d.action = LevelDecision::stopped;
    return d;
  }
  spdlog::info("{}: level {} added: {} cells of level {} marked, {} new points, {} problems in {} tiles", a.out, level, marked.size(),
               level - 1, d.plane.points.size(), added, space.tile_count());
  problems_so_far += added;
  d.done.assign(static_cast<std::size_t>(space.tile_count()), 0);
  return d;
}

}  // namespace

int run_levels(const RunArguments& a, const Ranks& r, const Job& job, std::vector<std::unique_ptr<Backend>>& backends) {
  long long problems_so_far = ScanSpace(job).problem_count();
  for (int level = 1; level <= job.refine.levels; ++level) {
    LevelDecision d;
    if (r.rank == 0) {
      try {
        d = decide_level(a, job, level, problems_so_far);
      } catch (const InputError& e) {
        d.action = LevelDecision::refuse;
        d.message = e.what();
      } catch (const std::exception& e) {
        d.action = LevelDecision::refuse;
        d.message = fmt::format("{}: level {}: {}", a.out, level, e.what());
      }
    }
    int action = d.action;
    MPI_Bcast(&action, 1, MPI_INT, 0, r.world);
    broadcast_string(d.message, r.world);
    if (action == LevelDecision::refuse) throw InputError(d.message);
    if (action == LevelDecision::stopped) {
      if (r.rank == 0) spdlog::info("stopped while adding level {} to {}: the atlas is as it was (run again to go on)", level, a.out);
      return exit_interrupted;
    }
    if (action == LevelDecision::stop) {
      if (r.rank == 0) spdlog::info("{}: {}", a.out, d.message);
      return 0;
    }
    std::vector<long long> lattice;
    for (const refine::LatticeIndex& q : d.plane.points) {
      lattice.push_back(q.i);
      lattice.push_back(q.j);
    }
    broadcast_longs(lattice, r.world);
    broadcast_bytes(d.done, r.world);
    int resumed = d.resumed;
    MPI_Bcast(&resumed, 1, MPI_INT, 0, r.world);
    std::vector<refine::LatticeIndex> points;
    for (std::size_t k = 0; k + 1 < lattice.size(); k += 2) points.push_back({lattice[k], lattice[k + 1]});
    d.plane = refine::job_plane(job, level, std::move(points));
    const ScanSpace space(job, d.plane);
    const int code = run_tiles(a, r, job, space, d.done, backends,
                               ScanPart{level_group(level), level_log_offset(level), "level " + std::to_string(level), resumed != 0});
    if (code != 0) return code;
  }
  return 0;
}

}  // namespace odeatlas

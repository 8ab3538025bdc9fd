// The refined levels in `odeatlas status` (see level_status.hpp).
#include "src/cli/level_status.hpp"

#include <fmt/format.h>

#include "src/atlas/atlas.hpp"
#include "src/atlas/atlas_check.hpp"
#include "src/atlas/h5.hpp"
#include "src/refine/atlas_levels.hpp"
#include "src/util/errors.hpp"

namespace odeatlas {

LevelStatus level_status(const std::string& path, const Job& job, bool verify) {
  LevelStatus s;
  std::vector<LevelPlane> planes;
  std::vector<std::size_t> cells;
  refine::StoredRefinement stored;
  {
    h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open " + path);
    const int n = refine::stored_batches(file);
    if (n == 0) return s;
    stored = refine::stored_refinement(file);
    for (int batch = 1; batch <= n; ++batch) {
      planes.push_back(refine::stored_plane(file, job, batch));
      cells.push_back(refine::stored_refined_cells(file, batch).size());
    }
  }
  // Per level, its batches together.
  struct Level {
    int batches = 0;
    long long cells = 0, points = 0, problems = 0, done = 0, tiles = 0, again = 0;
  };
  std::vector<Level> levels;
  for (std::size_t k = 0; k < planes.size(); ++k) {
    const ScanSpace space(job, planes[k]);
    const AtlasCheck check = check_level(path, job, space, verify);
    if (!check.damage.empty())
      throw InputError(fmt::format("{} is damaged: batch {} (level {}): {}", path, k + 1, planes[k].level, check.damage));
    if (levels.size() < static_cast<std::size_t>(planes[k].level)) levels.resize(static_cast<std::size_t>(planes[k].level));
    Level& l = levels[static_cast<std::size_t>(planes[k].level) - 1];
    ++l.batches;
    l.cells += static_cast<long long>(cells[k]);
    l.points += static_cast<long long>(planes[k].points.size());
    l.problems += space.problem_count();
    for (unsigned char d : check.complete) l.done += d;
    l.tiles += check.tiles;
    l.again += static_cast<long long>(check.unfinished_done.size());
  }
  s.lines += fmt::format("levels:     {} refined over {} x {}, factor {} per level, in {} batches\n", levels.size(), stored.axes.at(0),
                         stored.axes.at(1), stored.factor, planes.size());
  for (std::size_t k = 0; k < levels.size(); ++k) {
    const Level& l = levels[k];
    s.complete = s.complete && l.done == l.tiles;
    s.lines += fmt::format("level {}:    {} cells of level {} refined in {} batch{}: {} points, {} problems; {} of {} tiles done{}\n", k + 1,
                           l.cells, k, l.batches, l.batches == 1 ? "" : "es", l.points, l.problems, l.done, l.tiles,
                           l.again == 0 ? "" : fmt::format(" ({} to compute again)", l.again));
  }
  return s;
}

}  // namespace odeatlas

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
    const int n = refine::stored_levels(file);
    if (n == 0) return s;
    stored = refine::stored_refinement(file);
    for (int level = 1; level <= n; ++level) {
      planes.push_back(refine::stored_plane(file, job, level));
      cells.push_back(refine::stored_refined_cells(file, level).size());
    }
  }
  s.lines += fmt::format("levels:     {} refined over {} x {}, factor {} per level\n", planes.size(), stored.axes.at(0), stored.axes.at(1),
                         stored.factor);
  for (std::size_t k = 0; k < planes.size(); ++k) {
    const ScanSpace space(job, planes[k]);
    const AtlasCheck check = check_level(path, job, space, verify);
    if (!check.damage.empty()) throw InputError(fmt::format("{} is damaged: level {}: {}", path, k + 1, check.damage));
    long long done = 0;
    for (unsigned char d : check.complete) done += d;
    s.complete = s.complete && done == check.tiles;
    s.lines += fmt::format("level {}:    {} cells of level {} refined: {} points, {} problems; {} of {} tiles done{}\n", k + 1, cells[k], k,
                           planes[k].points.size(), space.problem_count(), done, check.tiles,
                           check.unfinished_done.empty() ? "" : fmt::format(" ({} to compute again)", check.unfinished_done.size()));
  }
  return s;
}

}  // namespace odeatlas

// Finding every focal point of a map, whatever its grid: every local minimum of the slowest
// passage (min_speed) below a threshold relative to the map's own scale is a candidate; each is
// screened by a few small nested windows (a focal point's minimum keeps falling as they shrink,
// an ordinary one levels off), the survivors are refined fully, and refined points within a map
// cell of each other are one focal point. No candidate can hide another: there is no exclusion
// radius on the coarse grid beyond the merging of neighbouring cells.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "src/analysis/focal_refinement.hpp"
#include "src/atlas/field_grid.hpp"

namespace odeatlas {

struct FocalSearchSettings {
  double threshold = 0.05;        ///< candidates: local minima below this fraction of the map's median min_speed
  double radius = 2;              ///< least distance between candidates, in map cells (neighbouring cells of one minimum)
  std::size_t candidates = 4000;  ///< at most this many, the lowest first
  RefinementSettings screen{3, 16, 4};  ///< 768 problems a candidate
  RefinementSettings refine;            ///< the survivors' (8 x 64 x 64 = 32,768 problems by default)
};

/// One candidate and what became of it.
struct FocalCandidate {
  double x = 0, y = 0;        ///< the map's estimate (coordinates)
  double map_min_speed = 0;   ///< the map's value there
  std::string verdict;        ///< "focal point", or why not
  RefinedFocalPoint screened, refined;  ///< refined: empty min_speeds when it was not refined
};

struct FocalSearch {
  std::vector<FocalCandidate> focal_points;  ///< the lowest refined min_speed first
  std::vector<FocalCandidate> rejected;
  double threshold = 0;      ///< the min_speed below which a minimum was a candidate
  long long problems = 0;    ///< integrated by the screening and the refinement together
};

/// Searches `speeds` (the map of min_speed over the job's axes x_axis, y_axis).
FocalSearch search_focal_points(const FieldGrid& speeds, const Job& job, std::size_t x_axis, std::size_t y_axis,
                                const FocalSearchSettings& settings, Backend& backend);

}  // namespace odeatlas

// What a job's [refine] table asks for (docs/jobs.md, "Adaptive scans"): which two axes are
// refined, how many levels of which factor, the ceiling on the problems, and the fields whose
// rules mark a cell for refinement. Pure data; src/job/refine_table.cpp reads it.
#pragma once

#include <string>
#include <vector>

#include "src/fields/field_table.hpp"
#include "src/refine/refinement_levels.hpp"

namespace odeatlas {

/// A field that drives the refinement, and its rule.
struct RefineDriver {
  Field field = Field::status;
  /// The entry along the field's trailing dimension (its index among output.components, or the
  /// event's index); -1 for a field without one.
  int trailing_index = -1;
  refine::MarkRule rule;
  std::string label;  ///< "period", "max[y1]": for messages and the atlas
};

struct RefineSettings {
  bool present = false;
  int axis_a = 0, axis_b = 1;  ///< the refined axes, indices into Job::axes (axis_a < axis_b)
  int levels = 0;              ///< levels after level 0
  int factor = 2;              ///< per axis and level
  long long max_problems = 0;  ///< the ceiling on every level's problems together; 0: none
  bool follow = true;          ///< follow boundaries past the cells their corners mark (refinement_marks.hpp)
  std::vector<RefineDriver> drivers;
  /// The table as canonical TOML, without `levels` and `max_problems`, with `follow` (what the levels already
  /// computed must agree with to be kept).
  std::string rules_text;
};

}  // namespace odeatlas

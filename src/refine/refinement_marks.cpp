// Marking a level's cells (see refinement_marks.hpp).
#include "src/refine/refinement_marks.hpp"

#include <stdexcept>

namespace odeatlas::refine {

std::vector<LatticeIndex> marked_cells(const Levels& levels, int level, const std::vector<MarkRule>& rules, long long slices,
                                       const FieldValue& value) {
  std::vector<LatticeIndex> out;
  for (const LatticeIndex& c : levels.cells(level)) {
    PointAt corners[4];
    const LatticeIndex at[4] = {c, {c.i + 1, c.j}, {c.i, c.j + 1}, {c.i + 1, c.j + 1}};
    for (int k = 0; k < 4; ++k) {
      const std::optional<PointAt> found = levels.find(level, at[k]);
      if (!found) throw std::logic_error("a corner of a cell of the level has no problem");
      corners[k] = *found;
    }
    bool marked = false;
    for (std::size_t r = 0; r < rules.size() && !marked; ++r)
      for (long long s = 0; s < slices && !marked; ++s) {
        const double v[4] = {value(r, corners[0], s), value(r, corners[1], s), value(r, corners[2], s), value(r, corners[3], s)};
        marked = marks(rules[r], v);
      }
    if (marked) out.push_back(c);
  }
  return out;
}

}  // namespace odeatlas::refine

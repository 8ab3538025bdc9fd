// A field's values for one tile, laid out as the atlas stores them ([problem or grid point]
// [trailing...], in the field's element type), taken from the tile's batch as the field
// table's Source says.
#pragma once

#include <vector>

#include "src/atlas/atlas.hpp"
#include "src/fields/field_table.hpp"
#include "src/job/job.hpp"
#include "src/scan/attractors.hpp"

namespace odeatlas {

/// Points into the batch where its layout already is the atlas's, else owns a rearranged copy.
struct FieldValues {
  const void* data = nullptr;
  std::vector<signed char> i8;
  std::vector<int> i32;
  std::vector<long long> i64;
  std::vector<double> f64;
};

/// Whether any of the job's fields is made from the grouping of members into attractors.
bool needs_attractors(const Job& job);

/// The values of `spec` for the tile; `attractors` is its grouping (needs_attractors).
void field_values(const FieldSpec& spec, const TileResult& tile, const Job& job, const Attractors& attractors,
                  FieldValues& out);

}  // namespace odeatlas

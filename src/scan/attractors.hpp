// Multistability: which ensemble members of a grid point share an attractor. Members coincide
// when they have the same period p >= 1 and their last p section points agree within a
// tolerance up to a cyclic shift (the same periodic orbit, sampled from another phase).
#pragma once

#include <vector>

#include "src/backends/backend.hpp"

namespace odeatlas {

struct Attractors {
  std::vector<int> index;      ///< per problem: its attractor at its grid point; -1: not periodic
  std::vector<int> count;      ///< per grid point: distinct periodic attractors found
  std::vector<double> share;   ///< per grid point x members: share of members on attractor k (NaN past count)
};

/// Groups the members of consecutive grid points (`members` problems each, in batch order) from
/// the batch's kept section points (ring layout) and periods; compares the first
/// `system_dimension` components.
Attractors group_attractors(const BatchResult& b, int members, int system_dimension, int section_slots, double tolerance);

}  // namespace odeatlas

// Per-problem rings of section samples in the structure-of-arrays storage of a whole batch.
#pragma once

#include "kernels/hd.hpp"

namespace odeatlas {

/// One problem's ring of `capacity` samples of `Slots` values each, in storage shared by the
/// `stride` problems of a batch: sample k (0-based, any number of them) lives in slot
/// k % capacity, its value v at values[(slot * Slots + v) * stride + problem], so a warp's
/// problems touch consecutive addresses.
template <int Slots>
struct SampleRing {
  double* values = nullptr;
  long long stride = 0;   ///< problems in the batch
  long long problem = 0;  ///< this problem's index in the batch
  int capacity = 0;       ///< slots: the last `capacity` samples are kept

  ODEATLAS_HD double& at(int k, int v) const {
    const long long slot = k % capacity;
    return values[(slot * Slots + v) * stride + problem];
  }
};

}  // namespace odeatlas

// The CUDA backend's state on one GPU, handed to a model's CUDA entry points
// (src/backends/model_entry.hpp): the stream, the GPU's sizes, how problems reach threads and
// which register budget runs, and the resident blocks of each kernel run so far.
#pragma once

#include <cuda_runtime.h>

#include <unordered_map>

#include "src/backends/cuda_block.hpp"

namespace odeatlas {

/// Throws std::runtime_error naming `what` when e is an error.
void check_cuda(cudaError_t e, const char* what);

struct CudaContext {
  /// How problems reach threads: a grid of one thread per problem, or resident threads taking
  /// problems from a queue (ODEATLAS_CUDA_SCHEDULE=grid|queue; docs/performance.md).
  enum class Schedule { grid, queue };  // in the order of the environment variable's names
  /// Which register budget runs (ODEATLAS_CUDA_VARIANT=auto|latency|occupancy).
  enum class Variant { automatic, latency, occupancy };  // likewise

  int device = 0;
  int multiprocessors = 0;
  int shared_per_sm = 0, reserved_shared_per_block = 0;  ///< bytes
  cudaStream_t stream = nullptr;  ///< this backend's work: backends of one GPU (run's workers) overlap
  Schedule schedule = Schedule::queue;
  Variant variant = Variant::automatic;
  /// Tiles one kernel holds at once in run_stream (cuda_tile_stream.hpp); 0: one kernel a tile.
  int kernel_tiles = 0;

  /// Blocks of `kernel` (of 128 threads) the whole GPU holds at once, worked out on its first
  /// batch. Its shared-memory carveout is set then to what those blocks need (their observers),
  /// so the rest of each multiprocessor's unified L1/shared memory stays L1 cache for the
  /// registers it spills.
  long long resident_blocks(const void* kernel);

 private:
  std::unordered_map<const void*, long long> resident_;
};

}  // namespace odeatlas

// The CUDA batch and trace kernels of one model, as templates: device code only, so that the
// same header serves nvcc (a built-in model's generated unit, through cuda_model_runs.cuh) and
// NVRTC (a model compiled at run time, src/runtime/cuda_kernels_source.cpp).
#pragma once

#include "kernels/batch.hpp"
#include "kernels/methods/all_methods.hpp"
#include "kernels/observers.hpp"
#include "src/backends/cuda_block.hpp"
#include "src/backends/cuda_tile_ring.hpp"

namespace odeatlas {

/// Each thread's workspace (its observers and the time loop's scratch: kernels/batch.hpp) lives
/// in shared memory (27-37 KB a block): its state, most of it unused by any one job or on most
/// steps, would otherwise hold registers through the whole time loop (docs/performance.md).
#define ODEATLAS_THREAD_WORKSPACE(Model, w)                                                          \
  static_assert(threads_per_block * sizeof(ProblemWorkspace<Model>) <= 48 * 1024,                   \
                "a block's static shared memory is at most 48 KB");                                 \
  __shared__ __align__(16) unsigned char workspace_storage[threads_per_block * sizeof(ProblemWorkspace<Model>)]; \
  ProblemWorkspace<Model>& w = reinterpret_cast<ProblemWorkspace<Model>*>(workspace_storage)[threadIdx.x]

/// One thread per problem. With a queue (`next` not null), a thread that finishes takes the next
/// problem not yet started, so lanes whose problems end early (early stop, short transients,
/// failures) refill instead of idling until the block's slowest problem ends.
template <class Method, class Model, int MinBlocks, Transient T>
__global__ void __launch_bounds__(threads_per_block, MinBlocks)
    batch_kernel(BatchView v, Protocol p, SolverSettings<Model::dimension> cfg, unsigned long long* next) {
  ODEATLAS_THREAD_WORKSPACE(Model, w);
  long long i = static_cast<long long>(blockIdx.x) * blockDim.x + threadIdx.x;
  const long long resident = static_cast<long long>(gridDim.x) * blockDim.x;
  while (i < v.count) {
    w.observers = BatchObservers<Model>{};
    solve_problem<Method, Model, T>(i, v, p, cfg, w);
    if (!next) break;
    i = resident + static_cast<long long>(atomicAdd(next, 1ULL));
  }
}

/// The same problems taken from a tile ring (cuda_tile_ring.hpp): the tiles the host publishes
/// while the kernel runs, `v` over all the ring's slots. A kernel of its own, so that
/// batch_kernel carries none of the ring's code (on an H100 the variational kernel ran 3 % slower
/// with it in: docs/performance.md). Compiled at the occupancy budget only: a ring holds more
/// problems than the GPU at once.
template <class Method, class Model, int MinBlocks, Transient T>
__global__ void __launch_bounds__(threads_per_block, MinBlocks)
    ring_kernel(BatchView v, Protocol p, SolverSettings<Model::dimension> cfg, TileRing ring) {
  ODEATLAS_THREAD_WORKSPACE(Model, w);
  for (long long i = ring_take(ring); i >= 0; i = ring_take(ring)) {
    w.observers = BatchObservers<Model>{};
    solve_problem<Method, Model, T>(i, v, p, cfg, w);
    ring_finish(ring, i);
  }
}

template <class Method, class Model>
__global__ void trace_kernel(const double* params, const double* y0, Protocol p,
                             SolverSettings<Model::dimension> cfg, TraceRecorder<Model::dimension> rec,
                             long long* counters, long long* rows_produced, int* status) {
  if (blockIdx.x != 0 || threadIdx.x != 0) return;
  *status = static_cast<int>(trace_problem<Method, Model>(params, y0, p, cfg, rec, counters));
  *rows_produced = rec.count;
}

}  // namespace odeatlas

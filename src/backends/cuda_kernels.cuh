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

/// One thread per problem. With a queue (`next` not null), a thread that finishes takes the next
/// problem not yet started, so lanes whose problems end early (early stop, short transients,
/// failures) refill instead of idling until the block's slowest problem ends. With a tile ring
/// (cuda_tile_ring.hpp), the problems come from the tiles the host publishes while the kernel
/// runs. Each thread's observers live in shared memory (27-37 KB a block): their state, most of
/// it unused by any one job, would otherwise hold registers through the whole time loop
/// (docs/performance.md).
template <class Method, class Model, int MinBlocks, Transient T>
__global__ void __launch_bounds__(threads_per_block, MinBlocks)
    batch_kernel(BatchView v, Protocol p, SolverSettings<Model::dimension> cfg, unsigned long long* next, TileRing ring) {
  using Recorders = BatchObservers<Model>;
  __shared__ __align__(16) unsigned char observer_storage[threads_per_block * sizeof(Recorders)];
  Recorders& obs = reinterpret_cast<Recorders*>(observer_storage)[threadIdx.x];
  const bool from_ring = ring.active();
  long long i = from_ring ? -1 : static_cast<long long>(blockIdx.x) * blockDim.x + threadIdx.x;
  const long long resident = static_cast<long long>(gridDim.x) * blockDim.x;
  for (;;) {
    if (from_ring) {  // one call site each: the ring's code inlined once
      if (i >= 0) ring_finish(ring, i);
      i = ring_take(ring);
      if (i < 0) break;
    } else if (i >= v.count) {
      break;
    }
    obs = Recorders{};
    solve_problem<Method, Model, T>(i, v, p, cfg, obs);
    if (!from_ring) {
      if (!next) break;
      i = resident + static_cast<long long>(atomicAdd(next, 1ULL));
    }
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

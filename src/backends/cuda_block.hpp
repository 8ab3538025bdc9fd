// The block size of every batch kernel and the blocks per multiprocessor of its occupancy
// variant: host and device code alike, nvcc's and NVRTC's.
#pragma once

namespace odeatlas {

/// Threads of a block of every batch kernel.
constexpr int threads_per_block = 128;

#ifndef ODEATLAS_CUDA_MIN_BLOCKS
#define ODEATLAS_CUDA_MIN_BLOCKS 4
#endif
#ifndef ODEATLAS_CUDA_MIN_BLOCKS_VARIATIONAL
#define ODEATLAS_CUDA_MIN_BLOCKS_VARIATIONAL 3
#endif
/// Each batch kernel comes in two register budgets: as many registers as it wants (lowest
/// latency per step, for batches the GPU holds at once) and room for this many blocks per
/// multiprocessor (more warps to hide latency, some registers spilled, for larger batches).
constexpr int occupancy_min_blocks = ODEATLAS_CUDA_MIN_BLOCKS;
/// The same for the variational kernels (Tangent<Model>, Lyapunov exponents), whose state is
/// twice the system's: on an H100 the campaign sample's ran 0.90x the time at 3 blocks (168
/// registers) against 4 (128, with spills), where the plain kernels ran 1.08-1.10x slower at 3
/// (docs/performance.md, 2026-12-22).
constexpr int variational_occupancy_min_blocks = ODEATLAS_CUDA_MIN_BLOCKS_VARIATIONAL;

/// The occupancy variant's blocks per multiprocessor for a plain or a variational kernel.
constexpr int occupancy_blocks(bool variational) {
  return variational ? variational_occupancy_min_blocks : occupancy_min_blocks;
}

}  // namespace odeatlas

// The block size of every batch kernel and the blocks per multiprocessor of its occupancy
// variant: host and device code alike, nvcc's and NVRTC's.
#pragma once

namespace odeatlas {

/// Threads of a block of every batch kernel.
constexpr int threads_per_block = 128;

#ifndef ODEATLAS_CUDA_MIN_BLOCKS
#define ODEATLAS_CUDA_MIN_BLOCKS 4
#endif
/// Each batch kernel comes in two register budgets: as many registers as it wants (lowest
/// latency per step, for batches the GPU holds at once) and room for this many blocks per
/// multiprocessor (more warps to hide latency, some registers spilled, for larger batches).
constexpr int occupancy_min_blocks = ODEATLAS_CUDA_MIN_BLOCKS;

}  // namespace odeatlas

// Many tiles in one kernel's queue (the CUDA backend's run_stream, cuda_tile_stream.hpp): the
// kernel's storage is a ring of `slots` tiles of up to `slot_capacity` problems each, problem j
// of slot s at index s * slot_capacity + j of one BatchView. The host publishes tiles into free
// slots while the kernel runs; a thread that finishes a problem takes the next one of the
// sequence of published tiles, so the slowest problems of one tile overlap the next tiles
// instead of holding the GPU with a few lanes each (on an H100 the paper campaign's early-stop
// sample spent most of its time so: docs/performance.md, 2026-12-22, third session).
//
// Host and device share: the sequence counter, per-slot finished counts and each slot's tile
// (its range of sequence indices, one 64-bit word: ring_range) and the host's word (tiles
// published, closed, cancelled) in device memory, written by the host's copies in stream order
// (a tile's inputs, its slot's range, then the word) and read with gpu-scope loads (a read of
// host memory for every problem taken held the kernel: 0.55 s for the valve's 7 ms tile on an
// H100); each slot's completion flag in mapped host memory, written once a tile with
// system-scope release. A tile's outputs are copied back once its last problem's thread has set
// its flag.
//
// A thread finds its sequence index among the slots' ranges, not among the newest tiles: a
// thread may draw an index of a tile not yet published and sleep, and while its tile waits for
// it, the other slots' tiles may complete and be replaced any number of times (a table of the
// newest 2 x slots tiles lost such indices: on an H100 the (4, 3) slice in tiles of 4,096
// through 32 slots ended with tiles never complete). A slot keeps its tile until the tile is
// complete, so the range of an index's tile stays in its slot until that index is taken and
// done; one word a range, so no read sees half of an old range and half of a new one.
#pragma once

namespace odeatlas {

/// A slot's tile as one word: its first sequence index (high 40 bits) and its problems (low 24
/// bits; 0: none yet). ring_range_fits says what it holds.
constexpr int ring_count_bits = 24;
constexpr unsigned long long ring_count_mask = (1ULL << ring_count_bits) - 1;
constexpr unsigned long long ring_range(long long start, long long count) {
  return static_cast<unsigned long long>(start) << ring_count_bits | static_cast<unsigned long long>(count);
}
constexpr bool ring_range_fits(long long last_index, long long largest_tile) {
  return largest_tile <= static_cast<long long>(ring_count_mask) && last_index < (1LL << (64 - ring_count_bits));
}

/// The host's word the device polls: (tiles published << 2) | closed << 1 | cancelled. One
/// word, so that one read tells a waiting thread all it waits for.
constexpr unsigned long long ring_closed = 2, ring_cancelled = 1;

struct TileRing {
  unsigned long long* next = nullptr;          ///< device: the next sequence index handed out
  unsigned long long* finished = nullptr;      ///< device [slots]: problems of the slot's tile finished
  const unsigned long long* ranges = nullptr;  ///< device [slots]: the slot's tile (ring_range)
  const unsigned long long* state = nullptr;   ///< device: published tiles, closed, cancelled
  int* complete = nullptr;                     ///< mapped [slots]: 1 once the slot's tile's outputs are written
  long long slot_capacity = 0;
  int slots = 0;
};

#if defined(__CUDACC__)
__device__ __forceinline__ unsigned long long ring_load_acquire(const unsigned long long* p) {
  unsigned long long v;
  asm volatile("ld.acquire.gpu.global.u64 %0, [%1];" : "=l"(v) : "l"(p) : "memory");
  return v;
}
__device__ __forceinline__ unsigned long long ring_load_relaxed(const unsigned long long* p) {
  unsigned long long v;
  asm volatile("ld.relaxed.gpu.global.u64 %0, [%1];" : "=l"(v) : "l"(p) : "memory");
  return v;
}
__device__ __forceinline__ void ring_store_release(int* p, int v) {
  asm volatile("st.release.sys.global.s32 [%0], %1;" ::"l"(p), "r"(v) : "memory");
}

/// The ring index of this thread's next problem, or -1 when there is none (the last tile is
/// published and handed out, or the run is cancelled). Waits (backing off to a millisecond
/// between polls of the host's word) while the sequence index it drew is in no slot yet.
__device__ inline long long ring_take(const TileRing& r) {
  const unsigned long long g = atomicAdd(r.next, 1ULL);
  unsigned pause = 1000;
  for (;;) {
    const unsigned long long state = ring_load_acquire(r.state);  // the slots' ranges as of this word
    if (state & ring_cancelled) return -1;
    for (int slot = 0; slot < r.slots; ++slot) {
      const unsigned long long range = ring_load_relaxed(r.ranges + slot);
      const unsigned long long start = range >> ring_count_bits, count = range & ring_count_mask;
      if (g >= start && g < start + count) return slot * r.slot_capacity + static_cast<long long>(g - start);
    }
    // Closed: every tile is published and every incomplete one is in a slot, so g is past the last.
    if (state & ring_closed) return -1;
    __nanosleep(pause);
    pause = pause < 1000000 ? 2 * pause : pause;
  }
}

/// Problem `i` (a ring index from ring_take) is stored: counts it, and the thread of a tile's
/// last problem flags the tile complete for the host.
__device__ inline void ring_finish(const TileRing& r, long long i) {
  const long long slot = i / r.slot_capacity;
  __threadfence_system();  // this problem's outputs before its count
  const unsigned long long done = atomicAdd(r.finished + slot, 1ULL) + 1;
  const unsigned long long count = ring_load_relaxed(r.ranges + slot) & ring_count_mask;  // its tile's: the slot keeps it until complete
  if (done != count) return;
  atomicExch(r.finished + slot, 0ULL);  // ready for the slot's next tile
  __threadfence_system();
  ring_store_release(r.complete + slot, 1);
}
#endif

}  // namespace odeatlas

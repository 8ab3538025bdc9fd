// Many tiles in one kernel's queue (the CUDA backend's run_stream, cuda_tile_stream.hpp): the
// kernel's storage is a ring of `slots` tiles of up to `slot_capacity` problems each, problem j
// of slot s at index s * slot_capacity + j of one BatchView. The host publishes tiles into free
// slots while the kernel runs; a thread that finishes a problem takes the next one of the
// sequence of published tiles, so the slowest problems of one tile overlap the next tiles
// instead of holding the GPU with a few lanes each (on an H100 the paper campaign's early-stop
// sample spent most of its time so: docs/performance.md, 2026-12-22, third session).
//
// Host and device share: the sequence counter, per-slot counts, the tile table and the host's
// word (tiles published, closed, cancelled) in device memory, the table and the word written by
// the host's copies in stream order (a tile's inputs, its table entry, then the word) and read
// with gpu-scope acquire (a read of host memory for every problem taken held the kernel: 0.55 s
// for the valve's 7 ms tile on an H100); each slot's completion flag in mapped host memory,
// written once a tile with system-scope release. A tile's outputs are copied back once its last
// problem's thread has set its flag.
#pragma once

namespace odeatlas {

/// One published tile in the table: its first problem's sequence index, its problems,
/// and the slot that holds them.
struct RingTile {
  long long start = 0, count = 0, slot = 0;
};

/// A slot's tile, in device memory: its problems.
struct RingSlot {
  long long count = 0;
};

/// The host's word the device polls: (tiles published << 2) | closed << 1 | cancelled. One
/// word, so that one read tells a waiting thread all it waits for.
constexpr unsigned long long ring_closed = 2, ring_cancelled = 1;

struct TileRing {
  unsigned long long* next = nullptr;          ///< device: the next sequence index handed out
  unsigned long long* finished = nullptr;      ///< device [slots]: problems of the slot's tile finished
  const RingSlot* slot_tiles = nullptr;        ///< device [slots]
  const RingTile* table = nullptr;             ///< device [table_size]: tile q at q % table_size
  const unsigned long long* state = nullptr;   ///< device: published tiles, closed, cancelled
  int* complete = nullptr;                     ///< mapped [slots]: 1 once the slot's tile's outputs are written
  long long slot_capacity = 0;
  int slots = 0;
  int table_size = 0;
};

#if defined(__CUDACC__)
__device__ __forceinline__ unsigned long long ring_load_acquire(const unsigned long long* p) {
  unsigned long long v;
  asm volatile("ld.acquire.gpu.global.u64 %0, [%1];" : "=l"(v) : "l"(p) : "memory");
  return v;
}
__device__ __forceinline__ long long ring_load_relaxed(const long long* p) {
  long long v;
  asm volatile("ld.relaxed.gpu.global.s64 %0, [%1];" : "=l"(v) : "l"(p) : "memory");
  return v;
}
__device__ __forceinline__ void ring_store_release(int* p, int v) {
  asm volatile("st.release.sys.global.s32 [%0], %1;" ::"l"(p), "r"(v) : "memory");
}

/// The ring index of this thread's next problem, or -1 when there is none (the last tile is
/// published and handed out, or the run is cancelled). Waits (backing off to a millisecond
/// between polls of the host's word) while the sequence index it drew lies beyond the tiles
/// published so far.
__device__ inline long long ring_take(const TileRing& r) {
  const long long g = static_cast<long long>(atomicAdd(r.next, 1ULL));
  unsigned pause = 1000;
  for (;;) {
    const unsigned long long state = ring_load_acquire(r.state);
    if (state & ring_cancelled) return -1;
    const long long published = static_cast<long long>(state >> 2);
    // The tile holding g is among the last `slots` published: every later one is unstarted.
    for (long long q = published - 1; q >= 0 && q >= published - r.slots; --q) {
      const RingTile* e = r.table + q % r.table_size;
      const long long start = ring_load_relaxed(&e->start);
      if (start > g) continue;
      const long long count = ring_load_relaxed(&e->count);
      if (g >= start + count) break;  // beyond the newest tile: wait for the next
      return ring_load_relaxed(&e->slot) * r.slot_capacity + (g - start);
    }
    if (state & ring_closed) return -1;  // published and closed in one word: nothing more comes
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
  const long long count = __ldcg(&r.slot_tiles[slot].count);
  if (static_cast<long long>(done) != count) return;
  atomicExch(r.finished + slot, 0ULL);  // ready for the slot's next tile
  __threadfence_system();
  ring_store_release(r.complete + slot, 1);
}
#endif

}  // namespace odeatlas

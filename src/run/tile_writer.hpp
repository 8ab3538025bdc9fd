// Writes finished tiles on its own thread, so the next tile computes while the last is written.
// A tile's data is made durable before its done flag is written: the writer syncs the file, then
// writes the flags of the tiles written before the sync, so a lost node or file system client can
// lose the last flags but never flag lost data. It syncs as soon as it is idle, but at most every
// min_gap seconds; under a stream of tiles, at the latest max_delay after the oldest unflagged one.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "src/atlas/atlas.hpp"

namespace odeatlas {

class TileWriter {
 public:
  TileWriter(ParallelAtlas& atlas, int rank, TileProvenance provenance, double min_gap = 0.25, double max_delay = 2.0);
  ~TileWriter();
  /// Queues a tile; waits while one tile is already waiting (one being written, one queued).
  void push(TileResult result);
  /// Writes what is queued, syncs, flags it done and stops the thread; rethrows a write failure.
  void finish();
  long long tiles_written() const { return written_; }
  const long long* status_counts() const { return counts_; }
  long long syncs() const { return syncs_; }
  double sync_seconds() const { return sync_seconds_; }

 private:
  void loop();
  void flag_pending();
  ParallelAtlas& atlas_;
  int rank_;
  TileProvenance provenance_;
  std::chrono::steady_clock::duration min_gap_, max_delay_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<TileResult> queue_;
  std::vector<TileDone> pending_;  ///< written, not yet synced and flagged
  std::chrono::steady_clock::time_point oldest_pending_, last_sync_;
  bool closing_ = false;
  std::exception_ptr error_;
  long long written_ = 0, syncs_ = 0;
  double sync_seconds_ = 0;
  long long counts_[atlas_status_columns] = {};
  std::thread thread_;
};

}  // namespace odeatlas

// Writes finished tiles on its own thread, so the next tile computes while the last is written.
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

#include "src/atlas/atlas.hpp"

namespace odeatlas {

class TileWriter {
 public:
  TileWriter(ParallelAtlas& atlas, int rank);
  ~TileWriter();
  /// Queues a tile; waits while one tile is already waiting (one being written, one queued).
  void push(TileResult result);
  /// Writes what is queued and stops the thread; rethrows a write failure.
  void finish();
  long long tiles_written() const { return written_; }
  const long long* status_counts() const { return counts_; }

 private:
  void loop();
  ParallelAtlas& atlas_;
  int rank_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<TileResult> queue_;
  bool closing_ = false;
  std::exception_ptr error_;
  long long written_ = 0;
  long long counts_[atlas_status_columns] = {};
  std::thread thread_;
};

}  // namespace odeatlas

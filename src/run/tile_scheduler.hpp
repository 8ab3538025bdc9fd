// Dynamic tile distribution over MPI ranks: every rank asks for its next tile when it is free
// (chaotic regions cost many times more than periodic ones), so fast ranks take more tiles.
// Rank 0 serves the others from a thread and itself by a direct call.
#pragma once

#include <mpi.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

namespace odeatlas {

class TileScheduler {
 public:
  /// `pending`: the tiles still to compute, identical on every rank; `sizes[i]` the problem
  /// count of pending[i] (for progress).
  TileScheduler(MPI_Comm comm, std::vector<long long> pending, std::vector<long long> sizes, double progress_seconds);
  ~TileScheduler();
  TileScheduler(const TileScheduler&) = delete;
  TileScheduler& operator=(const TileScheduler&) = delete;

  /// The next tile for this rank, or -1 when none is left or a stop was asked for anywhere.
  /// `finished` reports the problems this rank completed since its last call; `stopping`
  /// says this rank takes no more tiles (it will not ask again). Safe to call from several
  /// worker threads of a rank: their requests go to rank 0 one at a time.
  long long next(long long finished, bool stopping);

  /// Counts problems this rank completed without asking for a tile (tiles finishing after the
  /// last one was handed out, as many tiles in one kernel do). Rank 0 counts them at once; on
  /// other ranks, only while they have not yet been told that nothing is left (rank 0 stops
  /// listening then).
  void progress(long long finished);

  /// Rank 0: waits until every rank has been told there is nothing left. Call before close.
  void finish();

 private:
  long long take(long long finished, bool stopping);  // rank 0 only, under mutex_
  void serve();
  void report();

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  std::vector<long long> pending_, sizes_;
  std::size_t cursor_ = 0;
  bool stop_all_ = false;
  std::mutex mutex_;
  std::thread server_, reporter_;
  std::atomic<bool> reporting_{true};
  std::atomic<long long> done_problems_{0};
  long long total_problems_ = 0;
  double progress_seconds_;
  std::chrono::steady_clock::time_point start_;
  bool told_done_ = false;
  std::mutex request_mutex_;  ///< ranks other than 0: one request in flight
};

}  // namespace odeatlas

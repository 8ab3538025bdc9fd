// Writes finished tiles on its own thread (see tile_writer.hpp).
#include "src/run/tile_writer.hpp"

#include <spdlog/spdlog.h>

#include "src/util/clock.hpp"

namespace odeatlas {

TileWriter::TileWriter(ParallelAtlas& atlas, int rank, TileProvenance provenance, double sync_interval)
    : atlas_(atlas), rank_(rank), provenance_(std::move(provenance)), sync_interval_(sync_interval), thread_([this] { loop(); }) {}

TileWriter::~TileWriter() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void TileWriter::push(TileResult result) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [&] { return queue_.size() < 1 || error_; });
  if (error_) std::rethrow_exception(error_);
  queue_.push_back(std::move(result));
  cv_.notify_all();
}

void TileWriter::finish() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (error_) std::rethrow_exception(error_);
}

void TileWriter::flag_pending() {
  if (pending_.empty()) return;
  const auto start = std::chrono::steady_clock::now();
  atlas_.sync();  // the data first
  for (const TileDone& r : pending_) {
    atlas_.mark_done(r, rank_, provenance_);
    ++written_;
    for (int s = 0; s < atlas_status_columns; ++s) counts_[s] += r.counts[s];
  }
  ++syncs_;
  sync_seconds_ += seconds_since(start);
  spdlog::debug("{} tile(s) synced and flagged done in {:.3f} s", pending_.size(), seconds_since(start));
  pending_.clear();
}

void TileWriter::loop() {
  try {
    while (true) {
      TileResult r;
      bool have = false;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        const auto ready = [&] { return !queue_.empty() || closing_; };
        if (pending_.empty()) cv_.wait(lock, ready);
        else cv_.wait_until(lock, oldest_pending_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(sync_interval_), ready);
        if (!queue_.empty()) {
          r = std::move(queue_.front());
          queue_.pop_front();
          have = true;
        } else if (closing_) {
          lock.unlock();
          flag_pending();
          atlas_.sync();  // the last flags too
          return;
        }
      }
      cv_.notify_all();
      if (have) {
        const auto start = std::chrono::steady_clock::now();
        atlas_.write_fields(r);
        spdlog::debug("tile {} written in {:.3f} s", r.tile, seconds_since(start));
        if (pending_.empty()) oldest_pending_ = std::chrono::steady_clock::now();
        pending_.push_back(summarize_tile(r));
      }
      if (!pending_.empty() && std::chrono::steady_clock::now() - oldest_pending_ >= sync_interval_) flag_pending();
    }
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::current_exception();
    cv_.notify_all();
  }
}

}  // namespace odeatlas

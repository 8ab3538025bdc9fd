// Writes finished tiles on its own thread (see tile_writer.hpp).
#include "src/run/tile_writer.hpp"

#include <spdlog/spdlog.h>

#include "src/util/clock.hpp"

namespace odeatlas {

namespace {
std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}
}  // namespace

TileWriter::TileWriter(ParallelAtlas& atlas, int rank, TileProvenance provenance, double min_gap, double max_delay)
    : atlas_(atlas),
      rank_(rank),
      provenance_(std::move(provenance)),
      min_gap_(seconds(min_gap)),
      max_delay_(seconds(max_delay)),
      last_sync_(std::chrono::steady_clock::now() - seconds(min_gap)),
      thread_([this] { loop(); }) {}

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
  last_sync_ = std::chrono::steady_clock::now();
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
        else if (!cv_.wait_until(lock, last_sync_ + min_gap_, ready)) {  // idle: flag what is written
          lock.unlock();
          flag_pending();
          continue;
        }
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
      if (!pending_.empty() && std::chrono::steady_clock::now() - oldest_pending_ >= max_delay_) flag_pending();
    }
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::current_exception();
    cv_.notify_all();
  }
}

}  // namespace odeatlas

// Writes finished tiles on its own thread.
#include "src/run/tile_writer.hpp"

#include <spdlog/spdlog.h>

#include "src/util/clock.hpp"

namespace odeatlas {

TileWriter::TileWriter(ParallelAtlas& atlas, int rank) : atlas_(atlas), rank_(rank), thread_([this] { loop(); }) {}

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

void TileWriter::loop() {
  while (true) {
    TileResult r;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [&] { return !queue_.empty() || closing_; });
      if (queue_.empty()) return;
      r = std::move(queue_.front());
      queue_.pop_front();
    }
    cv_.notify_all();
    try {
      const auto start = std::chrono::steady_clock::now();
      atlas_.write_tile(r, rank_);
      spdlog::debug("tile {} written in {:.3f} s", r.tile, seconds_since(start));
      ++written_;
      for (int s : r.batch.status)
        if (s >= 0 && s < atlas_status_columns) ++counts_[s];
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = std::current_exception();
      cv_.notify_all();
      return;
    }
  }
}

}  // namespace odeatlas

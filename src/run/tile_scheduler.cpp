// Dynamic tile distribution over MPI ranks, with progress reports from rank 0.
#include "src/run/tile_scheduler.hpp"

#include <spdlog/spdlog.h>

#include <condition_variable>

namespace odeatlas {
namespace {
constexpr int tag_request = 4101;
constexpr int tag_reply = 4102;
constexpr long long report_only = 2;  ///< a request's second word: 0 asks, 1 asks and stops, 2 only reports

std::string duration_text(double s) {
  if (!(s >= 0) || s > 1e9) return "?";
  if (s < 120) return fmt::format("{:.0f} s", s);
  if (s < 7200) return fmt::format("{:.1f} min", s / 60);
  return fmt::format("{:.1f} h", s / 3600);
}
}  // namespace

TileScheduler::TileScheduler(MPI_Comm comm, std::vector<long long> pending, std::vector<long long> sizes,
                             double progress_seconds)
    : comm_(comm), pending_(std::move(pending)), sizes_(std::move(sizes)), progress_seconds_(progress_seconds),
      start_(std::chrono::steady_clock::now()) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  for (long long s : sizes_) total_problems_ += s;
  if (rank_ == 0) {
    if (size_ > 1) server_ = std::thread([this] { serve(); });
    if (progress_seconds_ > 0) reporter_ = std::thread([this] { report(); });
  }
}

TileScheduler::~TileScheduler() {
  reporting_ = false;
  if (server_.joinable()) server_.join();
  if (reporter_.joinable()) reporter_.join();
}

long long TileScheduler::take(long long finished, bool stopping) {
  done_problems_ += finished;
  if (stopping) stop_all_ = true;
  if (stop_all_ || cursor_ >= pending_.size()) return -1;
  return pending_[cursor_++];
}

long long TileScheduler::next(long long finished, bool stopping) {
  if (rank_ == 0) {
    std::lock_guard<std::mutex> lock(mutex_);
    return take(finished, stopping);
  }
  std::lock_guard<std::mutex> lock(request_mutex_);
  if (told_done_) return -1;
  long long request[2] = {finished, stopping ? 1 : 0};
  MPI_Send(request, 2, MPI_LONG_LONG, 0, tag_request, comm_);
  long long tile = -1;
  MPI_Recv(&tile, 1, MPI_LONG_LONG, 0, tag_reply, comm_, MPI_STATUS_IGNORE);
  if (tile < 0) told_done_ = true;
  return tile;
}

void TileScheduler::progress(long long finished) {
  if (finished <= 0) return;
  if (rank_ == 0) {
    done_problems_ += finished;
    return;
  }
  std::lock_guard<std::mutex> lock(request_mutex_);
  if (told_done_) return;
  long long request[2] = {finished, report_only};
  MPI_Send(request, 2, MPI_LONG_LONG, 0, tag_request, comm_);
}

void TileScheduler::serve() {
  int remaining = size_ - 1;  // ranks not yet told that nothing is left
  while (remaining > 0) {
    long long request[2];
    MPI_Status st;
    MPI_Recv(request, 2, MPI_LONG_LONG, MPI_ANY_SOURCE, tag_request, comm_, &st);
    if (request[1] == report_only) {  // progress(): no tile asked for, no reply
      done_problems_ += request[0];
      continue;
    }
    long long tile;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      tile = take(request[0], request[1] != 0);
    }
    MPI_Send(&tile, 1, MPI_LONG_LONG, st.MPI_SOURCE, tag_reply, comm_);
    if (tile < 0) --remaining;
  }
}

void TileScheduler::finish() {
  if (server_.joinable()) server_.join();
  reporting_ = false;
  if (reporter_.joinable()) reporter_.join();
}

void TileScheduler::report() {
  auto last = std::chrono::steady_clock::now();
  while (reporting_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last).count() < progress_seconds_) continue;
    last = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const long long done = done_problems_.load();
    const double rate = elapsed > 0 ? done / elapsed : 0;
    const double eta = rate > 0 ? (total_problems_ - done) / rate : -1;
    std::size_t handed;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      handed = cursor_;
    }
    spdlog::info("progress: {}/{} problems ({:.1f}%), {}/{} tiles handed out, {:.4g} problems/s, ETA {}", done,
                 total_problems_, total_problems_ ? 100.0 * done / total_problems_ : 100.0, handed, pending_.size(),
                 rate, duration_text(eta));
  }
}

}  // namespace odeatlas

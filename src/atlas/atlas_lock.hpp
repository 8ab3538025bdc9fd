// One writer per atlas: a lock file ATLAS.h5.lock beside the atlas, naming its holder (host,
// PID, the process's start time, the batch job id), created atomically with link(2) (O_EXCL
// where the file system has no hard links) and kept fresh by a heartbeat (its mtime, every
// 30 s). A lock is stale when its holder is gone: when it was taken by an earlier run of this
// same batch job (requeued: a later SLURM_RESTART_COUNT); on the holder's own host, when that
// PID no longer runs the process that took it; from any other host, when its heartbeat is older
// than the stale time (10 minutes, ODEATLAS_LOCK_STALE_SECONDS). docs/atlas.md says what it
// relies on.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>

namespace odeatlas {

std::string lock_path(const std::string& atlas_path);

/// Who holds (or held) a lock, as written in its file.
struct LockHolder {
  std::string host;
  long long pid = 0;
  long long process_start = 0;  ///< the process's start time in clock ticks since boot (/proc)
  std::string job_id;           ///< SLURM_JOB_ID (PBS, LSF, ...), "-" outside a batch job
  long long restart_count = 0;  ///< SLURM_RESTART_COUNT: a requeued job keeps its id
  double started = 0;           ///< Unix time the lock was taken
  std::string command;
  /// "host HOST, PID N, job J, since DATE"
  std::string describe() const;
};

/// What is at an atlas's lock path.
struct LockState {
  bool present = false;
  bool readable = false;  ///< its content names a holder
  bool stale = false;
  std::string why_stale;  ///< "its process (PID 12) is gone", "no heartbeat for 900 s"
  double heartbeat_age = 0;  ///< seconds since the holder last touched it
  LockHolder holder;
};

/// Looks at the lock of an atlas, read-only.
LockState inspect_lock(const std::string& atlas_path);

/// A lock held by this process; released (its file removed) when destroyed.
class AtlasLock {
 public:
  /// Takes the lock of `atlas_path`: replaces a stale one (said in the log), refuses a live one
  /// with an InputError naming its holder. `on_loss` runs (on the heartbeat's thread) if another
  /// process takes the lock over later (this one's heartbeat stopped for longer than the stale time).
  static std::unique_ptr<AtlasLock> acquire(const std::string& atlas_path, std::function<void()> on_loss = {});
  ~AtlasLock();
  AtlasLock(const AtlasLock&) = delete;
  AtlasLock& operator=(const AtlasLock&) = delete;

  const std::string& path() const { return path_; }
  /// False once another process has taken the lock over (this one's heartbeat stopped for
  /// longer than the stale time): the run must stop writing.
  bool still_ours() const { return !lost_.load(); }

 private:
  explicit AtlasLock(std::string path);
  void heartbeat();
  struct Beat;
  std::string path_;
  unsigned long long inode_ = 0;
  std::atomic<bool> lost_{false};
  std::function<void()> on_loss_;
  std::unique_ptr<Beat> beat_;
};

}  // namespace odeatlas

// The atlas lock (see atlas_lock.hpp).
#include "src/atlas/atlas_lock.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "src/util/command_line.hpp"
#include "src/util/errors.hpp"
#include "src/util/host_name.hpp"

namespace odeatlas {
namespace {

constexpr const char* lock_format = "odeatlas-lock-1";

double env_seconds(const char* name, double fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const double x = std::strtod(v, &end);
  return end && *end == '\0' && x > 0 ? x : fallback;
}

double stale_seconds() { return env_seconds("ODEATLAS_LOCK_STALE_SECONDS", 600); }
double heartbeat_seconds() { return env_seconds("ODEATLAS_LOCK_HEARTBEAT_SECONDS", 30); }

/// Field `k` (3 or later) of /proc/PID/stat; "" when unknown.
std::string process_stat_field(long long pid, int k) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(in, line)) return "";
  const std::size_t close = line.rfind(')');
  if (close == std::string::npos || close + 2 > line.size()) return "";
  std::istringstream rest(line.substr(close + 2));
  std::string field;
  for (int i = 3; i <= k && rest >> field; ++i)
    if (i == k) return field;
  return "";
}

/// The start time in clock ticks since boot (0: unknown).
long long process_start_ticks(long long pid) { return std::atoll(process_stat_field(pid, 22).c_str()); }

/// Whether the process has ended but is not yet reaped (a zombie answers kill(pid, 0)).
bool process_ended(long long pid) {
  const std::string state = process_stat_field(pid, 3);
  return state == "Z" || state == "X";
}

long long batch_restart_count() {
  const char* v = std::getenv("SLURM_RESTART_COUNT");
  return v ? std::atoll(v) : 0;
}

std::string batch_job_id() {
  for (const char* name : {"SLURM_JOB_ID", "PBS_JOBID", "LSB_JOBID", "FLUX_JOB_ID", "JOB_ID"})
    if (const char* v = std::getenv(name); v && *v) return v;
  return "-";
}

std::string read_file(const std::string& path, bool& ok) {
  std::ifstream in(path, std::ios::binary);
  ok = static_cast<bool>(in);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

bool parse_holder(const std::string& text, LockHolder& h) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || line != lock_format) return false;
  std::map<std::string, std::string> kv;
  while (std::getline(in, line)) {
    const std::size_t eq = line.find('=');
    if (eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  if (!kv.count("host") || !kv.count("pid")) return false;
  h.host = kv["host"];
  h.pid = std::atoll(kv["pid"].c_str());
  h.process_start = std::atoll(kv["process_start"].c_str());
  h.job_id = kv.count("job_id") ? kv["job_id"] : "-";
  h.restart_count = std::atoll(kv["restart_count"].c_str());
  h.started = std::atof(kv["started"].c_str());
  h.command = kv["command"];
  return h.pid > 0 && !h.host.empty();
}

std::string holder_text(const LockHolder& h) {
  std::ostringstream s;
  s << lock_format << "\nhost=" << h.host << "\npid=" << h.pid << "\nprocess_start=" << h.process_start
    << "\njob_id=" << h.job_id << "\nrestart_count=" << h.restart_count << "\nstarted=" << static_cast<long long>(h.started) << "\ncommand=" << h.command << "\n";
  return s.str();
}

/// Judges a readable lock: its holder is gone when, on this host, its PID is not running or runs
/// another process; from another host, when its heartbeat is older than the stale time.
void judge(LockState& s) {
  if (s.holder.job_id != "-" && s.holder.job_id == batch_job_id() && s.holder.restart_count < batch_restart_count()) {
    s.stale = true;  // one batch job runs once at a time: its earlier run is over
    s.why_stale = "its batch job " + s.holder.job_id + " was requeued (run " + std::to_string(s.holder.restart_count) +
                  ", this is run " + std::to_string(batch_restart_count()) + ")";
    return;
  }
  if (s.holder.host == host_name()) {
    if ((kill(static_cast<pid_t>(s.holder.pid), 0) != 0 && errno == ESRCH) || process_ended(s.holder.pid)) {
      s.stale = true;
      s.why_stale = "its process (PID " + std::to_string(s.holder.pid) + ") is gone";
      return;
    }
    const long long start = process_start_ticks(s.holder.pid);
    if (start && s.holder.process_start && start != s.holder.process_start) {
      s.stale = true;
      s.why_stale = "PID " + std::to_string(s.holder.pid) + " now runs another process";
    }
    return;
  }
  if (s.heartbeat_age > stale_seconds()) {
    s.stale = true;
    s.why_stale = "no heartbeat from host " + s.holder.host + " for " + std::to_string(static_cast<long long>(s.heartbeat_age)) +
                  " s (stale after " + std::to_string(static_cast<long long>(stale_seconds())) + " s)";
  }
}

LockState inspect_lock_file(const std::string& path, std::string* raw = nullptr) {
  LockState s;
  struct stat st;
  if (stat(path.c_str(), &st) != 0) return s;
  s.present = true;
  s.heartbeat_age = std::difftime(std::time(nullptr), st.st_mtime);
  bool ok = false;
  const std::string text = read_file(path, ok);
  if (raw) *raw = text;
  s.readable = ok && parse_holder(text, s.holder);
  if (s.readable) judge(s);
  else if (s.heartbeat_age > stale_seconds()) {
    s.stale = true;
    s.why_stale = "it names no holder and is " + std::to_string(static_cast<long long>(s.heartbeat_age)) + " s old";
  }
  return s;
}

bool write_whole(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return fsync(fd) == 0 || errno == EINVAL;
}

/// Creates `path` holding `text` if no file is there: true when this call created it.
/// link(2) of a complete private file is atomic on local and network file systems (NFS, Lustre,
/// GPFS); where hard links are not supported, O_CREAT|O_EXCL is.
bool create_exclusively(const std::string& path, const std::string& text) {
  const std::string mine = path + "." + host_name() + "." + std::to_string(getpid());
  const int fd = open(mine.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error("cannot create " + mine + ": " + std::strerror(errno));
  const bool written = write_whole(fd, text);
  close(fd);
  if (!written) {
    unlink(mine.c_str());
    throw std::runtime_error("cannot write " + mine + ": " + std::strerror(errno));
  }
  const int linked = link(mine.c_str(), path.c_str());
  const int link_errno = errno;
  struct stat st;
  const bool two_names = stat(mine.c_str(), &st) == 0 && st.st_nlink == 2;  // NFS: a lost reply to a link that was made
  unlink(mine.c_str());
  if (linked == 0 || two_names) return true;
  if (link_errno == EEXIST) return false;
  if (link_errno == EPERM || link_errno == ENOTSUP || link_errno == EOPNOTSUPP || link_errno == ENOSYS || link_errno == EMLINK) {
    const int x = open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (x < 0) {
      if (errno == EEXIST) return false;
      throw std::runtime_error("cannot create the lock " + path + ": " + std::strerror(errno));
    }
    const bool ok = write_whole(x, text);
    close(x);
    if (!ok) throw std::runtime_error("cannot write the lock " + path + ": " + std::strerror(errno));
    return true;
  }
  throw std::runtime_error("cannot create the lock " + path + ": " + std::strerror(link_errno));
}

std::string date_text(double unix_time) {
  const std::time_t t = static_cast<std::time_t>(unix_time);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  return buf;
}

/// Removes the private files of lock takers that died between making and removing them
/// (LOCK.HOST.PID, LOCK.stale.HOST.PID): on this host when their PID has ended, from other
/// hosts once they are older than the stale time.
void remove_dead_takers_files(const std::string& lock) {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::absolute(lock, ec);
  const std::string prefix = p.filename().string() + ".";
  for (const auto& entry : std::filesystem::directory_iterator(p.parent_path(), ec)) {
    std::string rest = entry.path().filename().string();
    if (rest.rfind(prefix, 0) != 0) continue;
    rest = rest.substr(prefix.size());
    if (rest.rfind("stale.", 0) == 0) rest = rest.substr(6);
    const std::size_t dot = rest.rfind('.');
    if (dot == std::string::npos) continue;
    const std::string host = rest.substr(0, dot);
    const long long pid = std::atoll(rest.c_str() + dot + 1);
    if (pid <= 0 || pid == getpid()) continue;
    bool dead;
    if (host == host_name()) {
      dead = (kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) || process_ended(pid);
    } else {
      struct stat st;
      dead = stat(entry.path().c_str(), &st) == 0 && std::difftime(std::time(nullptr), st.st_mtime) > stale_seconds();
    }
    if (dead) std::filesystem::remove(entry.path(), ec);
  }
}

}  // namespace

std::string lock_path(const std::string& atlas_path) { return atlas_path + ".lock"; }

std::string LockHolder::describe() const {
  return "host " + host + ", PID " + std::to_string(pid) + (job_id != "-" ? ", job " + job_id : "") +
         (started > 0 ? ", since " + date_text(started) : "");
}

LockState inspect_lock(const std::string& atlas_path) { return inspect_lock_file(lock_path(atlas_path)); }

struct AtlasLock::Beat {
  std::mutex m;
  std::condition_variable cv;
  bool stopping = false;
  std::thread thread;
};

AtlasLock::AtlasLock(std::string path) : path_(std::move(path)), beat_(std::make_unique<Beat>()) {}

std::unique_ptr<AtlasLock> AtlasLock::acquire(const std::string& atlas_path, std::function<void()> on_loss) {
  const std::string path = lock_path(atlas_path);
  LockHolder me;
  me.host = host_name();
  me.pid = getpid();
  me.process_start = process_start_ticks(me.pid);
  me.job_id = batch_job_id();
  me.restart_count = batch_restart_count();
  me.started = static_cast<double>(std::time(nullptr));
  me.command = command_line();
  const std::string text = holder_text(me);
  for (int attempt = 0; attempt < 8; ++attempt) {
    if (create_exclusively(path, text)) {
      std::unique_ptr<AtlasLock> lock(new AtlasLock(path));
      lock->on_loss_ = std::move(on_loss);
      struct stat st;
      if (stat(path.c_str(), &st) == 0) lock->inode_ = st.st_ino;
      lock->beat_->thread = std::thread([p = lock.get()] { p->heartbeat(); });
      remove_dead_takers_files(path);
      return lock;
    }
    std::string judged;
    const LockState s = inspect_lock_file(path, &judged);
    if (!s.present) continue;  // released meanwhile
    if (!s.stale) {
      if (!s.readable)
        throw InputError(atlas_path + " is locked by " + path + ", which names no holder (" +
                         std::to_string(static_cast<long long>(s.heartbeat_age)) +
                         " s old): if no run writes this atlas, remove the lock file");
      throw InputError(atlas_path + " is being written by another run (" + s.holder.describe() + "; lock " + path +
                       "): one writer per atlas. Wait for it or stop it; if no such run exists, remove the lock file");
    }
    // Stale: move it aside under a name of our own, and remove it only if it is still the
    // lock that was judged (another process may have replaced it in between).
    const std::string aside = path + ".stale." + me.host + "." + std::to_string(me.pid);
    if (rename(path.c_str(), aside.c_str()) != 0) continue;
    bool ok = false;
    const std::string moved = read_file(aside, ok);
    if (ok && moved == judged) {
      spdlog::warn("{}: replaced a stale lock ({}: {})", atlas_path, s.readable ? s.holder.describe() : "no holder named",
                   s.why_stale);
    } else if (link(aside.c_str(), path.c_str()) != 0) {
      spdlog::warn("{}: a lock taken while a stale one was replaced could not be put back", atlas_path);
    }
    unlink(aside.c_str());
  }
  throw InputError(atlas_path + ": could not take the lock " + path + " (other runs keep taking it)");
}

void AtlasLock::heartbeat() {
  const auto period = std::chrono::duration<double>(heartbeat_seconds());
  std::unique_lock<std::mutex> guard(beat_->m);
  while (!beat_->cv.wait_for(guard, period, [&] { return beat_->stopping; })) {
    struct stat st;
    if (stat(path_.c_str(), &st) != 0 || st.st_ino != inode_) {
      if (!lost_.exchange(true)) {
        spdlog::error("the lock {} was removed or taken over by another run: this run stops writing", path_);
        if (on_loss_) on_loss_();
      }
      continue;
    }
    utimensat(AT_FDCWD, path_.c_str(), nullptr, 0);  // the heartbeat: mtime = now (the server's time on NFS)
  }
}

AtlasLock::~AtlasLock() {
  {
    std::lock_guard<std::mutex> guard(beat_->m);
    beat_->stopping = true;
  }
  beat_->cv.notify_all();
  if (beat_->thread.joinable()) beat_->thread.join();
  struct stat st;
  if (stat(path_.c_str(), &st) == 0 && st.st_ino == inode_) unlink(path_.c_str());
}

}  // namespace odeatlas

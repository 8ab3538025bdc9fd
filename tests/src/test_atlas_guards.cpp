// The guards around an atlas: the lock (refusal, release, stale judgement), sizes, the budget's
// refusals, the key-by-key difference of two jobs, a creation stopped half-way.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>

#include "src/atlas/atlas.hpp"
#include "src/atlas/atlas_budget.hpp"
#include "src/atlas/atlas_lock.hpp"
#include "src/job/job_difference.hpp"
#include "src/job/job_parser.hpp"
#include "src/scan/scan_space.hpp"
#include "src/util/errors.hpp"
#include "src/util/host_name.hpp"

using namespace odeatlas;
namespace fs = std::filesystem;

namespace {

std::string temp_atlas(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("odeatlas-guards-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  fs::remove(path + ".lock");
  return path;
}

void write_lock(const std::string& atlas, const std::string& host, long long pid, double age_seconds) {
  {
    std::ofstream f(lock_path(atlas));
    f << "odeatlas-lock-1\nhost=" << host << "\npid=" << pid << "\nprocess_start=1\njob_id=77\nstarted=" << std::time(nullptr) << "\n";
  }
  const auto when = fs::file_time_type::clock::now() - std::chrono::seconds(static_cast<long long>(age_seconds));
  fs::last_write_time(lock_path(atlas), when);
}

std::string refusal(const std::string& atlas) {
  try {
    AtlasLock::acquire(atlas);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* small_job = R"(model = "harmonic"
[[axes]]
name = "y1"
linspace = [0, 1, 40]
[protocol]
t_end = 1
[output]
fields = ["status", "y_end"]
tile_size = 8
)";

}  // namespace

TEST(AtlasLock, OneHolderAtATimeAndReleasedWhenDone) {
  const std::string atlas = temp_atlas("one.h5");
  {
    auto lock = AtlasLock::acquire(atlas);
    const LockState s = inspect_lock(atlas);
    ASSERT_TRUE(s.present && s.readable);
    EXPECT_FALSE(s.stale);
    EXPECT_EQ(s.holder.pid, getpid());
    EXPECT_EQ(s.holder.host, host_name());
    const std::string why = refusal(atlas);  // this process is alive: the lock is held
    EXPECT_NE(why.find("is being written by another run (host " + host_name() + ", PID " + std::to_string(getpid())), std::string::npos) << why;
  }
  EXPECT_FALSE(fs::exists(lock_path(atlas)));
  EXPECT_EQ(refusal(atlas), "");
}

TEST(AtlasLock, StaleLocksAreJudgedByPidOnThisHostAndByHeartbeatElsewhere) {
  const std::string atlas = temp_atlas("stale.h5");
  const pid_t child = fork();
  if (child == 0) _exit(0);
  waitpid(child, nullptr, 0);  // a PID that is gone
  write_lock(atlas, host_name(), child, 0);
  LockState s = inspect_lock(atlas);
  EXPECT_TRUE(s.stale);
  EXPECT_NE(s.why_stale.find("is gone"), std::string::npos);
  EXPECT_EQ(refusal(atlas), "");  // taken over, then released
  write_lock(atlas, "another-node", 4242, 30);
  s = inspect_lock(atlas);
  EXPECT_FALSE(s.stale);
  EXPECT_NE(refusal(atlas).find("host another-node, PID 4242, job 77"), std::string::npos);
  write_lock(atlas, "another-node", 4242, 3600);
  s = inspect_lock(atlas);
  EXPECT_TRUE(s.stale);
  EXPECT_NE(s.why_stale.find("no heartbeat from host another-node for 3600 s"), std::string::npos) << s.why_stale;
  EXPECT_EQ(refusal(atlas), "");
  fs::remove(lock_path(atlas));
}

TEST(AtlasLock, FilesOfTakersThatDiedAreRemoved) {
  const std::string atlas = temp_atlas("takers.h5");
  const pid_t child = fork();
  if (child == 0) _exit(0);
  waitpid(child, nullptr, 0);
  const std::string dead = lock_path(atlas) + "." + host_name() + "." + std::to_string(child);
  const std::string dead_aside = lock_path(atlas) + ".stale." + host_name() + "." + std::to_string(child);
  const std::string live = lock_path(atlas) + "." + host_name() + "." + std::to_string(getppid());
  const std::string remote_fresh = lock_path(atlas) + ".node9.4242";
  for (const std::string& f : {dead, dead_aside, live, remote_fresh}) std::ofstream(f) << "x";
  { auto lock = AtlasLock::acquire(atlas); }
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_FALSE(fs::exists(dead_aside));
  EXPECT_TRUE(fs::exists(live));          // its process runs: it may be taking the lock right now
  EXPECT_TRUE(fs::exists(remote_fresh));  // another host's, younger than the stale time
  fs::remove(live);
  fs::remove(remote_fresh);
}

TEST(AtlasBudget, SizesAndRefusalsNameTheirLimits) {
  EXPECT_EQ(parse_size("500G", "--max-atlas-size"), 500e9);
  EXPECT_EQ(parse_size("2TB", "--max-atlas-size"), 2e12);
  EXPECT_EQ(parse_size("1GiB", "--max-atlas-size"), 1073741824.0);
  EXPECT_EQ(parse_size("4096", "--max-atlas-size"), 4096.0);
  for (const char* bad : {"", "G", "-1G", "12Q", "inf"}) EXPECT_THROW(parse_size(bad, "--max-atlas-size"), InputError) << bad;
  const Job job = parse_job(small_job, "small.toml");
  const ScanSpace space(job);
  const AtlasBudget b = atlas_budget(job, space, 1);
  // 5 tiles of 8: status (1 B) + y_end (8 B) per problem, allocated whole, plus metadata.
  EXPECT_GE(b.atlas_bytes, 40 * 9.0);
  EXPECT_LT(b.atlas_bytes, 1e6);
  const std::string path = temp_atlas("budget.h5");
  EXPECT_EQ(budget_problem(job, space, b, path, 0, 1), "");
  EXPECT_NE(budget_problem(job, space, b, path, 100, 1).find("above --max-atlas-size 100 B"), std::string::npos);
}

TEST(JobDifference, NamesTheKeysThatDiffer) {
  const Job a = parse_job(small_job, "a.toml");
  const Job b = parse_job(small_job, "b.toml", {"solver.rtol=1e-10", "axes.0.linspace=[0,2,40]"});
  const std::string d = job_difference(a.text, b.text);
  EXPECT_NE(d.find("axes[0].linspace: atlas [0, 1, 40], this job [0, 2, 40]"), std::string::npos) << d;
  EXPECT_NE(d.find("solver.rtol: atlas (none), this job 1e-10"), std::string::npos) << d;
  EXPECT_EQ(job_difference(a.text, a.text), "the job texts differ only in form");
}

TEST(CreateAtlas, AStoppedCreationLeavesNothing) {
  const Job job = parse_job(small_job, "small.toml");
  const ScanSpace space(job);
  const std::string path = temp_atlas("stopped.h5");
  std::atomic<bool> stop{true};
  EXPECT_THROW(create_atlas(path, job, space, &stop), CreationStopped);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(leftover_creations(path).empty());
  stop = false;
  create_atlas(path, job, space, &stop);
  EXPECT_TRUE(fs::exists(path));
  EXPECT_TRUE(leftover_creations(path).empty());
  fs::remove(path);
  fs::remove(path + ".runlog");
}

TEST(CreateAtlas, AFullDiskIsNamedAndLeavesNothing) {
  // A creation that runs out of space without the size check having foreseen it (the budget is
  // run's, not create_atlas's): on a 40 kB tmpfs. In a child process, which ends with _exit:
  // HDF5 keeps the file whose close failed, and the test binary's exit must not retry it.
  const fs::path where = fs::temp_directory_path() / ("odeatlas-full-" + std::to_string(getpid()));
  fs::create_directories(where);
  if (std::system(("mount -t tmpfs -o size=40k tmpfs " + where.string() + " 2>/dev/null").c_str()) != 0) {
    fs::remove(where);
    GTEST_SKIP() << "cannot mount a tmpfs here (not root?)";
  }
  const Job job = parse_job(small_job, "small.toml", {"axes.0.linspace=[0,1,4000]", "output.fields=[\"status\",\"y_end\",\"y0\"]"});
  const ScanSpace space(job);
  const std::string path = (where / "x.h5").string();
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  const pid_t child = fork();
  if (child == 0) {
    close(pipe_fds[0]);
    std::string message = "created";
    try {
      create_atlas(path, job, space);
    } catch (const std::exception& e) {
      message = e.what();
    }
    [[maybe_unused]] const ssize_t n = write(pipe_fds[1], message.data(), message.size());
    _exit(0);
  }
  close(pipe_fds[1]);
  std::string message;
  char buf[512];
  for (ssize_t n; (n = read(pipe_fds[0], buf, sizeof buf)) > 0;) message.append(buf, static_cast<std::size_t>(n));
  close(pipe_fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  const bool empty = fs::is_empty(where);
  std::system(("umount " + where.string()).c_str());
  fs::remove(where);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_NE(message.find("no space left on tmpfs (mounted at " + where.string() + ") for " + path), std::string::npos) << message;
  EXPECT_NE(message.find("nothing was written"), std::string::npos) << message;
  EXPECT_TRUE(empty) << "the temporary file was left";
}

// The rollback journal of in-place atlas changes (src/atlas/atlas_journal.hpp): a change not
// committed, or killed at any of its durable steps, leaves the file byte for byte as it was once
// rolled back; a committed one stays.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "src/atlas/atlas_journal.hpp"
#include "src/atlas/h5.hpp"

namespace fs = std::filesystem;
using namespace odeatlas;

namespace {

std::string temp_file(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("odeatlas-journal-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / name;
  fs::remove(p);
  fs::remove(p.string() + ".journal");
  return p.string();
}

std::vector<char> bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// A file with some content: groups, a chunked dataset, attributes.
void make_file(const std::string& path) {
  h5::Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create");
  std::vector<double> values(5000);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = 0.5 * static_cast<double>(i);
  h5::write_dataset(file, "values", values);
  h5::Handle levels(H5Gcreate2(file, "levels", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "group");
  h5::write_attribute(levels, "factor", 2LL);
}

/// What a batch addition does to the file: new groups with datasets and attributes, a changed
/// attribute of an old group.
void change_file(hid_t fapl, const std::string& path) {
  h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl), "open");
  for (int g = 1; g <= 6; ++g) {
    const std::string name = "/levels/" + std::to_string(g);
    h5::Handle group(H5Gcreate2(file, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "group");
    h5::write_attribute(group, "level", static_cast<long long>(g));
    std::vector<double> data(static_cast<std::size_t>(300 * g), -1.0 * g);
    h5::write_dataset(group, "field", data);
  }
  h5::Handle levels(H5Gopen2(file, "levels", H5P_DEFAULT), "levels");
  h5::write_attribute(levels, "factor", 3LL);
  h5::check(H5Fflush(file, H5F_SCOPE_GLOBAL), "flush");
}

bool has_group(const std::string& path, const char* name) {
  h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open");
  return H5Lexists(file, "levels", H5P_DEFAULT) > 0 && H5Lexists(file, name, H5P_DEFAULT) > 0;
}

}  // namespace

TEST(AtlasJournal, AChangeNotCommittedIsRolledBackByteForByte) {
  h5::quiet_errors();
  const std::string path = temp_file("uncommitted.h5");
  make_file(path);
  const std::vector<char> before = bytes_of(path);
  {
    JournaledChange change(path);
    EXPECT_TRUE(journal_pending(path));
    change_file(change.fapl(), path);
    EXPECT_GT(change.counts().writes, 0);
    EXPECT_GT(change.counts().bytes_journaled, 0);
    EXPECT_LT(change.counts().bytes_journaled, 16384);  // metadata only: the old bytes HDF5 rewrote
    EXPECT_NE(bytes_of(path), before);
  }
  EXPECT_FALSE(journal_pending(path));
  EXPECT_EQ(bytes_of(path), before);
  EXPECT_EQ(roll_back(path), -1);  // nothing pending
}

TEST(AtlasJournal, ACommittedChangeStays) {
  h5::quiet_errors();
  const std::string path = temp_file("committed.h5");
  make_file(path);
  {
    JournaledChange change(path);
    change_file(change.fapl(), path);
    change.commit();
  }
  EXPECT_FALSE(journal_pending(path));
  EXPECT_TRUE(has_group(path, "/levels/6"));
}

TEST(AtlasJournal, AChangeIsRefusedWhileAnotherIsPending) {
  const std::string path = temp_file("pending.h5");
  make_file(path);
  JournaledChange first(path);
  EXPECT_THROW(JournaledChange second(path), std::runtime_error);
}

// Kill -9 at every durable step of a change (each journal record made durable, each write of
// the file, the commit's sync and the journal's removal), in a forked child: rolled back, the
// file is byte for byte as it was; past the last step the change is there.
TEST(AtlasJournal, KilledAtAnyStepTheFileIsAsItWasOrChanged) {
  h5::quiet_errors();
  const std::string path = temp_file("killed.h5");
  int killed = 0;
  for (int step = 1; step < 1000; ++step) {
    make_file(path);
    const std::vector<char> before = bytes_of(path);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      setenv("ODEATLAS_FAULT_KILL_AT", std::to_string(step).c_str(), 1);
      journal_fault_reset();
      try {
        JournaledChange change(path);
        change_file(change.fapl(), path);
        change.commit();
      } catch (...) {
        _exit(3);
      }
      _exit(0);
    }
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    if (WIFEXITED(status)) {  // every step passed: the change is there
      ASSERT_EQ(WEXITSTATUS(status), 0);
      EXPECT_FALSE(journal_pending(path));
      EXPECT_TRUE(has_group(path, "/levels/6"));
      break;
    }
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    ++killed;
    ASSERT_TRUE(journal_pending(path)) << "step " << step;  // the journal goes last
    roll_back(path);
    EXPECT_FALSE(journal_pending(path));
    ASSERT_EQ(bytes_of(path), before) << "killed at step " << step;
  }
  EXPECT_GE(killed, 20);  // the change has at least this many durable steps
}

TEST(AtlasJournal, AFullDiskDuringTheChangeLeavesTheFileAsItWas) {
  h5::quiet_errors();
  const std::string path = temp_file("full.h5");
  for (int step : {1, 2, 5, 9}) {
    make_file(path);
    const std::vector<char> before = bytes_of(path);
    setenv("ODEATLAS_FAULT_ENOSPC_AT", std::to_string(step).c_str(), 1);
    journal_fault_reset();
    std::string failure;
    int error = 0;
    bool thrown = false;
    try {
      JournaledChange change(path);
      try {
        change_file(change.fapl(), path);
        change.commit();
      } catch (...) {
        failure = change.failure();
        error = change.failure_errno();
        throw;
      }
    } catch (const std::exception&) {
      thrown = true;
    }
    unsetenv("ODEATLAS_FAULT_ENOSPC_AT");
    EXPECT_TRUE(thrown) << "step " << step;
    EXPECT_EQ(error, ENOSPC) << "step " << step << ": " << failure;
    EXPECT_NE(failure.find("No space left"), std::string::npos) << failure;
    EXPECT_FALSE(journal_pending(path));
    EXPECT_EQ(bytes_of(path), before) << "step " << step;
  }
}

TEST(AtlasJournal, AJournalCutShortIsRolledBackAsFarAsItGoes) {
  h5::quiet_errors();
  const std::string path = temp_file("torn.h5");
  make_file(path);
  const std::vector<char> before = bytes_of(path);
  // A journal whose header is cut short: its change never wrote a byte of the file.
  { std::ofstream(path + ".journal", std::ios::binary) << "ODAJ"; }
  EXPECT_EQ(roll_back(path), 0);
  EXPECT_FALSE(journal_pending(path));
  EXPECT_EQ(bytes_of(path), before);
}

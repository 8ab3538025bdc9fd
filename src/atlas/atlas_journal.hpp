// Changes made to an atlas in place that no crash can leave half made: a rollback journal below
// HDF5. While a JournaledChange is open, the atlas is opened through a file driver of its own
// (POSIX reads and writes, as HDF5's sec2 driver) which, before a write overwrites bytes the file
// held when the change began, appends their old contents to ATLAS.journal and makes them durable;
// bytes past the old end of the file need no copy (a roll-back cuts the file back to its old
// size). commit() makes the atlas durable and then removes the journal: that removal is the
// moment the change happens. A change that is not committed (an exception, a stop, kill -9, a
// power cut) is rolled back: by the destructor at once, or by the next process that takes the
// atlas's lock (roll_back). The cost is the pre-images of the metadata HDF5 rewrites (kilobytes)
// and the change's own new bytes, not a copy of the atlas (docs/atlas.md, "Adding a batch").
#pragma once

#include <hdf5.h>

#include <map>
#include <string>

namespace odeatlas {

/// The journal of `atlas`'s change in progress: ATLAS.journal.
std::string journal_path(const std::string& atlas);

/// Whether a change of `atlas` in place did not finish: its journal is there.
bool journal_pending(const std::string& atlas);

/// Rolls back `atlas`'s unfinished change, if its journal is there: the old bytes written back,
/// the file cut to its old size, made durable, the journal removed. Returns the bytes restored
/// (-1: no change was pending). Only by the holder of the atlas's lock (or of the change).
long long roll_back(const std::string& atlas);

/// What one change wrote.
struct JournalCounts {
  long long writes = 0;            ///< the driver's writes
  long long bytes_written = 0;     ///< their bytes
  long long bytes_journaled = 0;   ///< old bytes copied into the journal
};

/// One change of an atlas in place: open the atlas with fapl() (H5F_ACC_RDWR), change it, close
/// every HDF5 handle on it, then commit(). Until commit, the destructor rolls the change back
/// (the handles on the file must be closed by then: declare this before them).
class JournaledChange {
 public:
  /// Begins the journal (refused where one is pending: roll it back first).
  explicit JournaledChange(const std::string& atlas);
  ~JournaledChange();
  JournaledChange(const JournaledChange&) = delete;
  JournaledChange& operator=(const JournaledChange&) = delete;

  /// A file access property list that opens the atlas through the journal.
  hid_t fapl() const { return fapl_; }
  /// Makes the changed atlas durable and removes the journal: from here on the change stays.
  void commit();
  const JournalCounts& counts() const { return counts_; }

  /// The driver's: the old bytes of [addr, addr + size) that lie below the old end of the file
  /// and are not yet journaled go into the journal, durable before it returns.
  void before_write(int fd, unsigned long long addr, unsigned long long size);
  /// The driver's: the file is about to be cut to `size` bytes.
  void before_truncate(int fd, unsigned long long size);
  /// The driver's: a write of `size` bytes was made.
  void wrote(unsigned long long size);
  /// The driver's: a write failed (HDF5 only hears that it did); the first failure is kept.
  void failed(const std::string& what, int error);
  /// The first failure of the driver's writes ("": none) and its errno (ENOSPC: the disk is full).
  const std::string& failure() const { return failure_; }
  int failure_errno() const { return failure_errno_; }

 private:
  void save(int fd, unsigned long long from, unsigned long long to);
  std::string atlas_, journal_;
  unsigned long long old_size_ = 0;
  int journal_fd_ = -1;
  unsigned long long journal_end_ = 0;  ///< the journal's size: where the next record goes
  hid_t fapl_ = -1;
  bool committed_ = false;
  std::map<unsigned long long, unsigned long long> saved_;  ///< journaled ranges [first, second)
  std::string failure_;
  int failure_errno_ = 0;
  JournalCounts counts_;
};

/// Test hooks at the durable steps of journaled changes (a journal record made durable, a write
/// of the atlas, the commit's sync and the journal's removal), counted over the process from 1:
/// ODEATLAS_FAULT_KILL_AT=N kills the process (SIGKILL) at step N; ODEATLAS_FAULT_ENOSPC_AT=N
/// fails step N as a full disk would (errno ENOSPC). Unset or 0: never.
void journal_fault_point();
/// Counts the steps from 1 again (a test's forked child).
void journal_fault_reset();

}  // namespace odeatlas

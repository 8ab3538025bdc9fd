// The rollback journal of in-place atlas changes (see atlas_journal.hpp) and its HDF5 file driver.
#include "src/atlas/atlas_journal.hpp"

#include <H5FDpublic.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace odeatlas {
namespace {

// The journal: a header (magic, the atlas's size when the change began, a checksum), then
// records (offset, length, checksum, the old bytes), each made durable before the atlas's bytes
// it keeps are overwritten. A record cut short by a crash is one whose write never happened.
constexpr char journal_magic[8] = {'O', 'D', 'A', 'J', 'R', 'N', 'L', '1'};
constexpr std::size_t header_bytes = 8 + 8 + 8, record_header_bytes = 8 + 8 + 8;

std::uint64_t checksum(const unsigned char* p, std::size_t n, std::uint64_t h = 1469598103934665603ULL) {
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ULL;
  }
  return h;
}
std::uint64_t checksum_of(std::uint64_t a, std::uint64_t b) {
  const std::uint64_t v[2] = {a, b};
  return checksum(reinterpret_cast<const unsigned char*>(v), sizeof v);
}

/// A failed system call of the journal or its driver, with its errno (ENOSPC: the disk is full).
struct JournalIoError : std::runtime_error {
  int error;
  JournalIoError(const std::string& what, int e) : std::runtime_error(what), error(e) {}
};

JournalIoError system_error(const std::string& what, const std::string& path) {
  const int e = errno;
  return JournalIoError(what + " " + path + ": " + std::strerror(e), e);
}

void write_all(int fd, const void* data, std::size_t n, unsigned long long at, const std::string& path) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t k = ::pwrite(fd, p, n, static_cast<off_t>(at));
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) throw system_error("cannot write", path);
    p += k;
    n -= static_cast<std::size_t>(k);
    at += static_cast<unsigned long long>(k);
  }
}

/// Reads up to n bytes at `at`; returns how many there were.
std::size_t read_some(int fd, void* data, std::size_t n, unsigned long long at) {
  char* p = static_cast<char*>(data);
  std::size_t got = 0;
  while (got < n) {
    const ssize_t k = ::pread(fd, p + got, n - got, static_cast<off_t>(at + got));
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) break;
    got += static_cast<std::size_t>(k);
  }
  return got;
}

void sync_fd(int fd, const std::string& path) {
  if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) throw system_error("cannot sync", path);
}

/// Makes a file's creation or removal in `path`'s folder durable.
void sync_folder_of(const std::string& path) {
  const std::filesystem::path folder = std::filesystem::absolute(path).parent_path();
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// ---- the file driver: POSIX I/O as HDF5's sec2, every write announced to the change first ----

struct JournalFapl {
  JournaledChange* change;
};

struct JournalFile {
  H5FD_t pub;  // HDF5's part, first
  int fd = -1;
  haddr_t eoa = 0, eof = 0;
  dev_t device = 0;
  ino_t inode = 0;
  JournaledChange* change = nullptr;
};

JournalFile* as_file(H5FD_t* f) { return reinterpret_cast<JournalFile*>(f); }
const JournalFile* as_file(const H5FD_t* f) { return reinterpret_cast<const JournalFile*>(f); }

void* fapl_get(H5FD_t* f) {
  auto* out = static_cast<JournalFapl*>(std::malloc(sizeof(JournalFapl)));
  if (out) out->change = as_file(f)->change;
  return out;
}
void* fapl_copy(const void* p) {
  auto* out = static_cast<JournalFapl*>(std::malloc(sizeof(JournalFapl)));
  if (out) *out = *static_cast<const JournalFapl*>(p);
  return out;
}
herr_t fapl_free(void* p) {
  std::free(p);
  return 0;
}

H5FD_t* driver_open(const char* name, unsigned flags, hid_t fapl, haddr_t) {
  // Only an existing atlas, for reading and writing: the change's own file.
  if ((flags & (H5F_ACC_CREAT | H5F_ACC_TRUNC | H5F_ACC_EXCL)) || !(flags & H5F_ACC_RDWR)) return nullptr;
  const auto* info = static_cast<const JournalFapl*>(H5Pget_driver_info(fapl));
  if (!info || !info->change) return nullptr;
  const int fd = ::open(name, O_RDWR);
  if (fd < 0) return nullptr;
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    return nullptr;
  }
  auto* f = new JournalFile{};
  f->fd = fd;
  f->eof = static_cast<haddr_t>(st.st_size);
  f->device = st.st_dev;
  f->inode = st.st_ino;
  f->change = info->change;
  return &f->pub;
}

herr_t driver_close(H5FD_t* f) {
  JournalFile* file = as_file(f);
  const int rc = ::close(file->fd);
  delete file;
  return rc == 0 ? 0 : -1;
}

int driver_cmp(const H5FD_t* a, const H5FD_t* b) {
  const JournalFile *x = as_file(a), *y = as_file(b);
  if (x->device != y->device) return x->device < y->device ? -1 : 1;
  if (x->inode != y->inode) return x->inode < y->inode ? -1 : 1;
  return 0;
}

herr_t driver_query(const H5FD_t*, unsigned long* flags) {
  if (flags)
    *flags = H5FD_FEAT_AGGREGATE_METADATA | H5FD_FEAT_ACCUMULATE_METADATA | H5FD_FEAT_DATA_SIEVE | H5FD_FEAT_AGGREGATE_SMALLDATA |
             H5FD_FEAT_POSIX_COMPAT_HANDLE;
  return 0;
}

haddr_t driver_get_eoa(const H5FD_t* f, H5FD_mem_t) { return as_file(f)->eoa; }
herr_t driver_set_eoa(H5FD_t* f, H5FD_mem_t, haddr_t addr) {
  as_file(f)->eoa = addr;
  return 0;
}
haddr_t driver_get_eof(const H5FD_t* f, H5FD_mem_t) { return as_file(f)->eof; }
herr_t driver_get_handle(H5FD_t* f, hid_t, void** handle) {
  if (!handle) return -1;
  *handle = &as_file(f)->fd;
  return 0;
}

herr_t driver_read(H5FD_t* f, H5FD_mem_t, hid_t, haddr_t addr, size_t size, void* buffer) {
  const std::size_t got = read_some(as_file(f)->fd, buffer, size, addr);
  if (got < size) std::memset(static_cast<char*>(buffer) + got, 0, size - got);  // past the end: zeros, as sec2
  return 0;
}

/// Runs a write's steps; a failure is told to the change (HDF5 hears only that the write
/// failed) and makes it false.
template <class Steps>
bool reported(JournalFile* file, Steps&& steps) {
  try {
    steps();
    return true;
  } catch (const JournalIoError& e) {
    file->change->failed(e.what(), e.error);
  } catch (const std::exception& e) {
    file->change->failed(e.what(), 0);
  }
  return false;
}

herr_t driver_write(H5FD_t* f, H5FD_mem_t, hid_t, haddr_t addr, size_t size, const void* buffer) {
  JournalFile* file = as_file(f);
  if (!reported(file, [&] {
        file->change->before_write(file->fd, addr, size);
        journal_fault_point();
        write_all(file->fd, buffer, size, addr, "the atlas");
        file->change->wrote(size);
      }))
    return -1;
  file->eof = std::max<haddr_t>(file->eof, addr + size);
  return 0;
}

herr_t driver_truncate(H5FD_t* f, hid_t, hbool_t) {
  JournalFile* file = as_file(f);
  if (file->eoa == file->eof) return 0;
  if (!reported(file, [&] {
        file->change->before_truncate(file->fd, file->eoa);
        if (::ftruncate(file->fd, static_cast<off_t>(file->eoa)) != 0) throw system_error("cannot set the size of", "the atlas");
      }))
    return -1;
  file->eof = file->eoa;
  return 0;
}

herr_t driver_flush(H5FD_t*, hid_t, hbool_t) { return 0; }  // commit() syncs the file

herr_t driver_lock(H5FD_t* f, hbool_t rw) {
  if (::flock(as_file(f)->fd, (rw ? LOCK_EX : LOCK_SH) | LOCK_NB) == 0 || errno == ENOSYS) return 0;
  return -1;
}
herr_t driver_unlock(H5FD_t* f) {
  if (::flock(as_file(f)->fd, LOCK_UN) == 0 || errno == ENOSYS) return 0;
  return -1;
}

H5FD_class_t make_driver_class() {
  H5FD_class_t c;
  std::memset(&c, 0, sizeof c);
  c.name = "odeatlas_journal";
  c.maxaddr = (static_cast<haddr_t>(1) << (8 * sizeof(off_t) - 1)) - 1;
  c.fc_degree = H5F_CLOSE_WEAK;
  c.fapl_size = sizeof(JournalFapl);
  c.fapl_get = fapl_get;
  c.fapl_copy = fapl_copy;
  c.fapl_free = fapl_free;
  c.open = driver_open;
  c.close = driver_close;
  c.cmp = driver_cmp;
  c.query = driver_query;
  c.get_eoa = driver_get_eoa;
  c.set_eoa = driver_set_eoa;
  c.get_eof = driver_get_eof;
  c.get_handle = driver_get_handle;
  c.read = driver_read;
  c.write = driver_write;
  c.flush = driver_flush;
  c.truncate = driver_truncate;
  c.lock = driver_lock;
  c.unlock = driver_unlock;
  const H5FD_mem_t free_lists[H5FD_MEM_NTYPES] = H5FD_FLMAP_DICHOTOMY;  // as sec2: metadata and raw data apart
  std::memcpy(c.fl_map, free_lists, sizeof free_lists);
  return c;
}

hid_t journal_driver() {
  static const H5FD_class_t cls = make_driver_class();
  static const hid_t id = H5FDregister(&cls);
  if (id < 0) throw std::runtime_error("HDF5: cannot register the atlas journal's file driver");
  return id;
}

}  // namespace

std::string journal_path(const std::string& atlas) { return atlas + ".journal"; }

bool journal_pending(const std::string& atlas) {
  struct stat st;
  return ::stat(journal_path(atlas).c_str(), &st) == 0;
}

namespace {
long long fault_steps = 0;
long long fault_setting(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::atoll(v) : 0LL;
}
}  // namespace

void journal_fault_point() {
  ++fault_steps;
  if (fault_steps == fault_setting("ODEATLAS_FAULT_KILL_AT")) std::raise(SIGKILL);
  if (fault_steps == fault_setting("ODEATLAS_FAULT_ENOSPC_AT"))
    throw JournalIoError(std::string("cannot write: ") + std::strerror(ENOSPC) + " (ODEATLAS_FAULT_ENOSPC_AT)", ENOSPC);
}

void journal_fault_reset() { fault_steps = 0; }

long long roll_back(const std::string& atlas) {
  const std::string journal = journal_path(atlas);
  const int jfd = ::open(journal.c_str(), O_RDONLY);
  if (jfd < 0) {
    if (errno == ENOENT) return -1;
    throw system_error("cannot open", journal);
  }
  std::vector<unsigned char> bytes;
  {
    struct stat st;
    if (::fstat(jfd, &st) != 0) {
      ::close(jfd);
      throw system_error("cannot read", journal);
    }
    bytes.resize(static_cast<std::size_t>(st.st_size));
    const std::size_t got = read_some(jfd, bytes.data(), bytes.size(), 0);
    ::close(jfd);
    bytes.resize(got);
  }
  long long restored = 0;
  std::uint64_t head[3] = {};
  if (bytes.size() >= header_bytes) std::memcpy(head, bytes.data(), header_bytes);
  // A header cut short (or none) was being written: no byte of the atlas had been touched.
  const bool started = bytes.size() >= header_bytes && std::memcmp(head, journal_magic, 8) == 0 && head[2] == checksum_of(head[0], head[1]);
  if (started) {
    const unsigned long long old_size = head[1];
    const int fd = ::open(atlas.c_str(), O_RDWR);
    if (fd < 0) throw system_error("cannot open", atlas + " to roll back its unfinished change (journal " + journal + ")");
    try {
      for (std::size_t at = header_bytes; at + record_header_bytes <= bytes.size();) {
        std::uint64_t rec[3];
        std::memcpy(rec, bytes.data() + at, record_header_bytes);
        const std::uint64_t offset = rec[0], length = rec[1];
        if (length > bytes.size() - at - record_header_bytes) break;  // cut short: its write never happened
        const unsigned char* old = bytes.data() + at + record_header_bytes;
        if (rec[2] != checksum(old, length, checksum_of(offset, length))) break;
        write_all(fd, old, length, offset, atlas);
        restored += static_cast<long long>(length);
        at += record_header_bytes + length;
      }
      if (::ftruncate(fd, static_cast<off_t>(old_size)) != 0) throw system_error("cannot cut back", atlas);
      sync_fd(fd, atlas);
    } catch (...) {
      ::close(fd);
      throw;
    }
    ::close(fd);
  }
  if (std::remove(journal.c_str()) != 0) throw system_error("cannot remove", journal);
  sync_folder_of(journal);
  return restored;
}

JournaledChange::JournaledChange(const std::string& atlas) : atlas_(atlas), journal_(journal_path(atlas)) {
  struct stat st;
  if (::stat(atlas.c_str(), &st) != 0) throw system_error("cannot change", atlas);
  old_size_ = static_cast<unsigned long long>(st.st_size);
  journal_fd_ = ::open(journal_.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (journal_fd_ < 0) {
    if (errno == EEXIST) throw std::runtime_error(atlas + " has an unfinished change (" + journal_ + "): roll it back first");
    throw system_error("cannot create", journal_);
  }
  try {
    std::uint64_t head[3];
    std::memcpy(head, journal_magic, 8);
    head[1] = old_size_;
    head[2] = checksum_of(head[0], head[1]);
    write_all(journal_fd_, head, header_bytes, 0, journal_);
    journal_end_ = header_bytes;
    sync_fd(journal_fd_, journal_);
    sync_folder_of(journal_);
    fapl_ = H5Pcreate(H5P_FILE_ACCESS);
    const JournalFapl info{this};
    if (fapl_ < 0 || H5Pset_driver(fapl_, journal_driver(), &info) < 0) throw std::runtime_error("HDF5: the atlas journal's file access list");
  } catch (...) {
    if (fapl_ >= 0) H5Pclose(fapl_);
    ::close(journal_fd_);
    std::remove(journal_.c_str());
    throw;
  }
}

JournaledChange::~JournaledChange() {
  if (fapl_ >= 0) H5Pclose(fapl_);
  if (journal_fd_ >= 0) ::close(journal_fd_);
  if (committed_) return;
  try {
    roll_back(atlas_);
  } catch (const std::exception&) {
    // The journal stays: the next run (under the atlas's lock) rolls the change back.
  }
}

void JournaledChange::save(int fd, unsigned long long from, unsigned long long to) {
  std::vector<unsigned char> record(record_header_bytes + (to - from));
  unsigned char* old = record.data() + record_header_bytes;
  const std::size_t got = read_some(fd, old, to - from, from);
  if (got != to - from) throw std::runtime_error("cannot read " + atlas_ + " to journal it");
  const std::uint64_t rec[3] = {from, to - from, checksum(old, to - from, checksum_of(from, to - from))};
  std::memcpy(record.data(), rec, record_header_bytes);
  write_all(journal_fd_, record.data(), record.size(), journal_end_, journal_);
  journal_end_ += record.size();
  saved_[from] = to;
  counts_.bytes_journaled += static_cast<long long>(to - from);
}

void JournaledChange::before_write(int fd, unsigned long long addr, unsigned long long size) {
  const unsigned long long end = std::min(addr + size, old_size_);
  bool appended = false;
  for (unsigned long long at = addr; at < end;) {
    // The journaled range holding `at`, if any, else the next one after it.
    auto next = saved_.upper_bound(at);
    if (next != saved_.begin()) {
      const auto before = std::prev(next);
      if (before->second > at) {
        at = before->second;
        continue;
      }
    }
    const unsigned long long gap_end = next == saved_.end() ? end : std::min(end, next->first);
    save(fd, at, gap_end);
    appended = true;
    at = gap_end;
  }
  if (appended) {
    journal_fault_point();
    sync_fd(journal_fd_, journal_);
  }
}

void JournaledChange::before_truncate(int fd, unsigned long long size) {
  if (size < old_size_) before_write(fd, size, old_size_ - size);
}

void JournaledChange::failed(const std::string& what, int error) {
  if (!failure_.empty()) return;  // the first failure is the cause
  failure_ = what;
  failure_errno_ = error;
}

void JournaledChange::wrote(unsigned long long size) {
  ++counts_.writes;
  counts_.bytes_written += static_cast<long long>(size);
}

void JournaledChange::commit() {
  // A write that failed where HDF5 could not say so (closing the file, whose errors its
  // handle's destructor drops) fails the change.
  if (!failure_.empty()) throw JournalIoError(failure_, failure_errno_);
  try {
    const int fd = ::open(atlas_.c_str(), O_RDONLY);
    if (fd < 0) throw system_error("cannot open", atlas_);
    try {
      journal_fault_point();
      sync_fd(fd, atlas_);
    } catch (...) {
      ::close(fd);
      throw;
    }
    ::close(fd);
    journal_fault_point();
    if (std::remove(journal_.c_str()) != 0) throw system_error("cannot remove", journal_);
  } catch (const JournalIoError& e) {
    failed(e.what(), e.error);
    throw;
  }
  committed_ = true;
  sync_folder_of(journal_);
}

}  // namespace odeatlas

// The cache of compiled models (see object_cache.hpp).
#include "src/runtime/object_cache.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "src/util/errors.hpp"

namespace odeatlas {

std::string cache_folder() {
  std::filesystem::path dir;
  if (const char* c = std::getenv("ODEATLAS_CACHE_DIR"); c && *c) dir = c;
  else if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) dir = std::filesystem::path(x) / "odeatlas";
  else if (const char* h = std::getenv("HOME"); h && *h) dir = std::filesystem::path(h) / ".cache" / "odeatlas";
  else throw InputError("no cache folder for compiled models: set ODEATLAS_CACHE_DIR (or HOME)");
  dir /= "models";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError("cannot make the cache folder " + dir.string() + ": " + ec.message() + " (set ODEATLAS_CACHE_DIR)");
  return dir.string();
}

std::string cached_file(const std::string& key, const std::string& suffix, const std::function<void(const std::string&)>& build,
                        bool& built) {
  built = false;
  const std::filesystem::path dir = cache_folder();
  const std::string path = (dir / (key + suffix)).string();
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) return path;
  const std::string lock_path = (dir / (key + ".lock")).string();
  const int lock = open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock < 0) throw InputError("cannot open the cache lock " + lock_path);
  struct Unlock {
    int fd;
    ~Unlock() {
      flock(fd, LOCK_UN);
      close(fd);
    }
  } unlock{lock};
  if (flock(lock, LOCK_EX) != 0) throw InputError("cannot lock " + lock_path);
  if (std::filesystem::exists(path, ec)) return path;  // another process built it while this one waited
  const std::string part = path + ".part" + std::to_string(getpid());
  try {
    build(part);
  } catch (...) {
    std::filesystem::remove(part, ec);
    throw;
  }
  std::filesystem::rename(part, path, ec);
  if (ec) {
    std::filesystem::remove(part, ec);
    throw InputError("cannot write " + path + " in the cache");
  }
  built = true;
  return path;
}

}  // namespace odeatlas

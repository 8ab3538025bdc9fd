// Free space and memory (see disk_space.hpp).
#include "src/util/disk_space.hpp"

#include <fmt/format.h>
#include <sys/stat.h>
#include <sys/statvfs.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace odeatlas {

FileSystemSpace file_system_of(const std::string& path) {
  FileSystemSpace fs;
  std::error_code ec;
  const std::filesystem::path folder = std::filesystem::absolute(path, ec).parent_path();
  struct statvfs v;
  if (statvfs(folder.c_str(), &v) != 0) return fs;
  fs.known = true;
  fs.free_bytes = static_cast<double>(v.f_bavail) * static_cast<double>(v.f_frsize);
  // The mount point: the longest /proc/mounts entry that is a prefix of the folder's real path.
  const std::string real = std::filesystem::weakly_canonical(folder, ec).string();
  std::ifstream mounts("/proc/mounts");
  std::string line;
  while (std::getline(mounts, line)) {
    std::istringstream in(line);
    std::string device, mount;
    in >> device >> mount;
    const bool prefix = real == mount || (real.compare(0, mount.size(), mount) == 0 &&
                                          (mount == "/" || (real.size() > mount.size() && real[mount.size()] == '/')));
    if (prefix && mount.size() >= fs.mount_point.size()) {
      fs.mount_point = mount;
      fs.device = device;
    }
  }
  return fs;
}

std::string describe_file_system(const FileSystemSpace& fs, const std::string& path) {
  if (fs.device.empty()) return std::filesystem::absolute(path).parent_path().string();
  return fs.device + " (mounted at " + fs.mount_point + ")";
}

double available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key, unit;
  double value = 0;
  while (in >> key >> value >> unit)
    if (key == "MemAvailable:") return value * 1024.0;
  return 0;
}

std::string format_bytes(double bytes) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB"};
  int u = 0;
  while (bytes >= 1000 && u < 6) {
    bytes /= 1000;
    ++u;
  }
  return u == 0 ? fmt::format("{:.0f} B", bytes) : fmt::format("{:.3g} {}", bytes, units[u]);
}

}  // namespace odeatlas

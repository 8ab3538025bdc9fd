// The file system a path lives on (device, mount point, free bytes) and the host's available
// memory: what a run checks before it creates an atlas.
#pragma once

#include <string>

namespace odeatlas {

struct FileSystemSpace {
  bool known = false;
  std::string device;       ///< as /proc/mounts names it ("/dev/vda1", "server:/export", "tmpfs")
  std::string mount_point;  ///< where it is mounted
  double free_bytes = 0;    ///< available to this user
};

/// The file system holding the folder of `path` (the file itself need not exist).
FileSystemSpace file_system_of(const std::string& path);

/// "DEVICE (mounted at MOUNT)", or the folder when unknown.
std::string describe_file_system(const FileSystemSpace& fs, const std::string& path);

/// MemAvailable of /proc/meminfo in bytes (0: unknown).
double available_memory_bytes();

/// Bytes as "1.5 GB", "640 kB" (decimal units).
std::string format_bytes(double bytes);

}  // namespace odeatlas

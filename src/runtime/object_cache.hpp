// Compiled run-time models, kept between runs: the user's cache folder (ODEATLAS_CACHE_DIR, else
// $XDG_CACHE_HOME/odeatlas, else ~/.cache/odeatlas), one file per key, written atomically (built
// beside, then renamed). Many processes starting at once build a key once: the first takes the
// key's lock and builds, the others wait for the lock and find the file.
#pragma once

#include <functional>
#include <string>

namespace odeatlas {

/// The cache folder (created); InputError when it cannot be.
std::string cache_folder();

/// The path of `key` + `suffix` in the cache folder, built by `build(path_to_write)` unless it is
/// there already; `built` says whether this call built it.
std::string cached_file(const std::string& key, const std::string& suffix, const std::function<void(const std::string&)>& build,
                        bool& built);

}  // namespace odeatlas

// Elapsed wall time for timings and log lines.
#pragma once

#include <chrono>

namespace odeatlas {

/// Seconds from `start` to now on the steady clock.
inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace odeatlas

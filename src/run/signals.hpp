// SIGTERM, SIGINT and SIGUSR1 (what SLURM sends before a time limit) ask a scan to stop:
// no new tiles, abandon the ones in flight, flush, exit with exit_interrupted.
#pragma once

#include <atomic>

namespace odeatlas {

/// Exit code of a scan stopped by a signal; the atlas is consistent and `odeatlas run` on it
/// resumes (EX_TEMPFAIL, so batch scripts can requeue on it).
constexpr int exit_interrupted = 75;

/// Set by the handlers; read by the scan loop and the backends (as BatchRequest::cancel).
std::atomic<bool>& stop_requested();
/// The signal that asked to stop (0 if none).
int stop_signal();

void install_stop_handlers();

}  // namespace odeatlas

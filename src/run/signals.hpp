// SIGTERM, SIGINT and SIGUSR1 (what SLURM sends before a time limit) ask a scan to stop:
// no new tiles, abandon the ones in flight, flush, exit with exit_interrupted. A watchdog makes
// sure the stop happens within seconds in every phase (creation, the scan, the final flush).
#pragma once

#include <atomic>
#include <string>

namespace odeatlas {

/// Exit code of a scan stopped by a signal; the atlas is consistent and `odeatlas run` on it
/// resumes (EX_TEMPFAIL, so batch scripts can requeue on it).
constexpr int exit_interrupted = 75;

/// Set by the handlers; read by the scan loop and the backends (as BatchRequest::cancel).
std::atomic<bool>& stop_requested();
/// The signal that asked to stop (0 if none).
int stop_signal();

/// Installs the handlers and the watchdog: once a stop is asked for, the process has
/// `grace_seconds` (ODEATLAS_STOP_GRACE_SECONDS, default 5) to end by itself; past that the
/// watchdog removes the files registered below and ends the process with exit_interrupted.
/// What that leaves is what kill -9 leaves: an atlas whose done flags name only tiles whose data
/// is in place, and no half-made file. Call it again after a library that may install its own
/// handlers (MPI): the watchdog starts once.
void install_stop_handlers();

/// Files that a forced stop removes (a temporary atlas being created, this process's lock).
void remove_on_forced_stop(const std::string& path);
void keep_on_forced_stop(const std::string& path);

}  // namespace odeatlas

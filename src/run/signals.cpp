// Stop handlers for SIGTERM, SIGINT and SIGUSR1, and the watchdog that bounds a stop's time.
#include "src/run/signals.hpp"

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <mutex>
#include <set>
#include <thread>

namespace odeatlas {
namespace {
std::atomic<bool> flag{false};
volatile std::sig_atomic_t which = 0;

extern "C" void on_stop_signal(int sig) {
  which = sig;
  flag.store(true);
}

std::mutex registry_mutex;
std::set<std::string>& registry() {
  static auto* files = new std::set<std::string>;  // never destroyed: the watchdog may fire during exit
  return *files;
}

double grace_seconds() {
  const char* v = std::getenv("ODEATLAS_STOP_GRACE_SECONDS");
  char* end = nullptr;
  const double x = v ? std::strtod(v, &end) : 0;
  return v && end && *end == '\0' && x > 0 ? x : 5.0;
}

void watchdog(double grace) {
  using namespace std::chrono_literals;
  while (which == 0) std::this_thread::sleep_for(50ms);  // a signal, not a stop the run asked of itself
  std::this_thread::sleep_for(std::chrono::duration<double>(grace));
  std::lock_guard<std::mutex> guard(registry_mutex);
  for (const std::string& f : registry()) unlink(f.c_str());
  std::fprintf(stderr, "odeatlas: stop forced %.3g s after signal %d (the atlas resumes as after kill -9)\n", grace,
               static_cast<int>(which));
  std::fflush(stderr);
  _exit(exit_interrupted);
}
}  // namespace

std::atomic<bool>& stop_requested() { return flag; }
int stop_signal() { return which; }

void install_stop_handlers() {
  struct sigaction sa = {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGTERM, SIGINT, SIGUSR1}) sigaction(sig, &sa, nullptr);
  static std::once_flag watchdog_started;
  std::call_once(watchdog_started, [] { std::thread(watchdog, grace_seconds()).detach(); });
}

void remove_on_forced_stop(const std::string& path) {
  std::lock_guard<std::mutex> guard(registry_mutex);
  registry().insert(path);
}

void keep_on_forced_stop(const std::string& path) {
  std::lock_guard<std::mutex> guard(registry_mutex);
  registry().erase(path);
}

}  // namespace odeatlas

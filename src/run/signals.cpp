// Stop handlers for SIGTERM, SIGINT and SIGUSR1.
#include "src/run/signals.hpp"

#include <csignal>
#include <initializer_list>

namespace odeatlas {
namespace {
std::atomic<bool> flag{false};
volatile std::sig_atomic_t which = 0;

extern "C" void on_stop_signal(int sig) {
  which = sig;
  flag.store(true);
}
}  // namespace

std::atomic<bool>& stop_requested() { return flag; }
int stop_signal() { return which; }

void install_stop_handlers() {
  struct sigaction sa = {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGTERM, SIGINT, SIGUSR1}) sigaction(sig, &sa, nullptr);
}

}  // namespace odeatlas

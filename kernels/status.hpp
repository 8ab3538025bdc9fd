// How one problem's integration ended; stored per problem, never thrown.
#pragma once

namespace odeatlas {

enum class Status : int {
  running = -1,        ///< not finished yet (only seen between phases)
  completed = 0,       ///< reached the end time
  event_limit = 1,     ///< stopped after the N-th occurrence of the chosen event
  max_steps = 2,       ///< the attempted-step budget ran out
  step_underflow = 3,  ///< the step size fell below the minimum step
  non_finite = 4,      ///< the state (or its error estimate) stopped being finite
  chatter = 5,         ///< events accumulated in finite time (e.g. Zeno impacts)
  time_limit = 6,      ///< an event-stopped protocol reached its end time first
};

constexpr int status_count = 7;

inline const char* status_name(Status s) {
  switch (s) {
    case Status::running: return "running";
    case Status::completed: return "completed";
    case Status::event_limit: return "event_limit";
    case Status::max_steps: return "max_steps";
    case Status::step_underflow: return "step_underflow";
    case Status::non_finite: return "non_finite";
    case Status::chatter: return "chatter";
    case Status::time_limit: return "time_limit";
  }
  return "unknown";
}

}  // namespace odeatlas

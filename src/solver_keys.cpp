// The named solver constants and their valid ranges.
#include "src/solver_keys.hpp"

#include <fmt/format.h>

#include <cmath>

#include "src/util/errors.hpp"

namespace odeatlas {
namespace {

struct KeyBinding {
  SolverKey key;
  void (*set)(SolverOptions&, double);
  double lower;       ///< the value must be > lower (or >= when inclusive)
  bool inclusive;
  double upper;       ///< and <= upper
  bool integer;
};

const std::vector<KeyBinding>& bindings() {
  static const std::vector<KeyBinding> b = {
      {{"safety", "fraction of the optimal step taken (0, 1]"}, [](SolverOptions& o, double v) { o.control.safety = v; }, 0, false, 1, false},
      {{"min_growth", "smallest factor a rejected step shrinks by (0, 1)"}, [](SolverOptions& o, double v) { o.control.min_growth = v; }, 0, false, 1, false},
      {{"max_growth", "largest factor an accepted step grows by (>= 1)"}, [](SolverOptions& o, double v) { o.control.max_growth = v; }, 1, true, HUGE_VAL, false},
      {{"min_step", "smallest step before status step_underflow (> 0)"}, [](SolverOptions& o, double v) { o.control.min_step = v; }, 0, false, HUGE_VAL, false},
      {{"max_step", "longest step (> 0)"}, [](SolverOptions& o, double v) { o.control.max_step = v; }, 0, false, HUGE_VAL, false},
      {{"initial_step", "first step of a problem (> 0)"}, [](SolverOptions& o, double v) { o.control.initial_step = v; }, 0, false, HUGE_VAL, false},
      {{"double_precision_step_factor", "1: the step-size factor's power in double precision, as before 2026-12-22 (0 or 1; default 0: single)"}, [](SolverOptions& o, double v) { o.control.double_precision_factor = v != 0; }, 0, true, 1, true},
      {{"event_time_tolerance", "width in time to which events are located, relative to max(1,|t|) (> 0)"}, [](SolverOptions& o, double v) { o.events.time_tolerance = v; }, 0, false, HUGE_VAL, false},
      {{"event_surface_tolerance", "|g| at or below which a state is on an event surface (>= 0)"}, [](SolverOptions& o, double v) { o.events.surface_tolerance = v; }, 0, true, HUGE_VAL, false},
      {{"event_probes", "interior points per step checked for crossings (integer >= 0; default 0 where every watched event is affine and the method's extension the cubic Hermite one, else 1)"}, [](SolverOptions& o, double v) { o.events.probes = static_cast<int>(v); }, 0, true, 1000, true},
      {{"watch_all_events", "1: look for every event of the model, also pure detections the job neither stops at nor records (0 or 1; default 0)"}, [](SolverOptions& o, double v) { o.watch_all_events = v != 0; }, 0, true, 1, true},
      {{"chatter_interval", "event recurrences closer than this (relative to max(1,|t|)) count towards chatter (> 0)"}, [](SolverOptions& o, double v) { o.events.chatter_interval = v; }, 0, false, HUGE_VAL, false},
      {{"chatter_count", "that many close recurrences in a row end the problem with status chatter (integer >= 1)"}, [](SolverOptions& o, double v) { o.events.chatter_count = static_cast<int>(v); }, 1, true, 1e9, true},
      {{"max_steps", "attempted steps before status max_steps (integer >= 1)"}, [](SolverOptions& o, double v) { o.max_steps = static_cast<long long>(v); }, 1, true, 1e18, true},
      {{"tangent_tolerance", "error tolerance of the tangent vector of a Lyapunov exponent, relative to its size (> 0; default 10 x the smallest of the system's tolerances, at least 1e-6)"}, [](SolverOptions& o, double v) { o.tangent_tolerance = v; }, 0, false, 1, false},
  };
  return b;
}

}  // namespace

const std::vector<SolverKey>& solver_keys() {
  static const std::vector<SolverKey> keys = [] {
    std::vector<SolverKey> k;
    for (const KeyBinding& b : bindings()) k.push_back(b.key);
    return k;
  }();
  return keys;
}

void set_solver_key(SolverOptions& o, const std::string& key, double value) {
  for (const KeyBinding& b : bindings()) {
    if (key != b.key.name) continue;
    const bool above = b.inclusive ? value >= b.lower : value > b.lower;
    if (!std::isfinite(value) || !above || value > b.upper || (b.integer && value != std::floor(value)))
      throw InputError(fmt::format("solver setting {} = {:g} is out of range: {}", key, value, b.key.description));
    b.set(o, value);
    return;
  }
  std::string known;
  for (const KeyBinding& b : bindings()) known += (known.empty() ? "" : ", ") + std::string(b.key.name);
  throw InputError("unknown solver setting '" + key + "' (known: " + known + ")");
}

void validate_solver_options(const SolverOptions& o, int dimension) {
  auto check_tolerances = [&](const std::vector<double>& t, const char* name) {
    if (t.size() != 1 && static_cast<int>(t.size()) != dimension)
      throw InputError(std::string(name) + " has " + std::to_string(t.size()) + " values; give 1 or " +
                       std::to_string(dimension) + " (one per component)");
    for (double v : t)
      if (!(v >= 0) || !std::isfinite(v)) throw InputError(std::string(name) + " must be finite and >= 0");
  };
  check_tolerances(o.rtol, "rtol");
  check_tolerances(o.atol, "atol");
  for (int i = 0; i < dimension; ++i) {
    const double r = o.rtol.size() == 1 ? o.rtol[0] : o.rtol[i];
    const double a = o.atol.size() == 1 ? o.atol[0] : o.atol[i];
    if (r == 0 && a == 0) throw InputError("rtol and atol are both 0 for y" + std::to_string(i + 1));
  }
  if (o.fixed_step < 0 || !std::isfinite(o.fixed_step)) throw InputError("the fixed step dt must be > 0");
  if (o.control.min_step > o.control.max_step) throw InputError("solver setting min_step exceeds max_step");
}

}  // namespace odeatlas

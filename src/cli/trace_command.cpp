// `odeatlas trace`: one trajectory, printed as CSV rows of events, section samples and steps.
#include "src/cli/trace_command.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>

#include "kernels/observers.hpp"
#include "kernels/status.hpp"
#include "src/backends/backend.hpp"
#include "src/model_catalog.hpp"
#include "src/runtime/runtime_models.hpp"
#include "src/solver_keys.hpp"
#include "src/util/errors.hpp"
#include "src/util/parse.hpp"

namespace odeatlas {

CLI::App* add_trace_command(CLI::App& app, TraceArguments& a) {
  CLI::App* c = app.add_subcommand("trace", "integrate one trajectory and print CSV rows (kind,t,y1,...,yn)");
  c->add_option("model", a.model, "model name (see `odeatlas models`); with --model-file, the file's model's (or nothing)");
  c->add_option("--model-file", a.model_file, "a model header (docs/models.md), compiled at run time");
  c->add_option("--y0", a.y0, "initial state v1,...,vn")->required();
  c->add_option("--set", a.sets, "parameter override name=value (repeatable)");
  c->add_option("--t-end", a.t_end, "end time (default: the end of the section protocol; none with --max-events)");
  c->add_option("--method", a.method, "rk4 | rkck45 | dopri5")->check(CLI::IsMember({"rk4", "rkck45", "dopri5"}));
  c->add_option("--rtol", a.rtol, "relative tolerance, one value or one per component");
  c->add_option("--atol", a.atol, "absolute tolerance, one value or one per component");
  c->add_option("--dt", a.dt, "fixed step (any method; the step of rk4)");
  c->add_option("--max-events", a.max_events, "EVENT=N: stop after the N-th occurrence of EVENT");
  c->add_option("--section-period", a.section_period, "period T of the stroboscopic section");
  c->add_option("--transient", a.transient, "section periods before recording starts");
  c->add_option("--samples", a.samples, "section samples recorded after the transient");
  c->add_option("--solver", a.solver_settings, "solver constant key=value (repeatable; see docs/solver.md)");
  c->add_flag("--steps", a.steps, "also print every accepted step");
  c->add_option("--backend", a.backend, "cpu | cuda | auto")->check(CLI::IsMember({"cpu", "cuda", "auto"}));
  c->add_option("--max-rows", a.max_rows, "most rows kept (default 1000000)");
  return c;
}

namespace {

/// The named built-in model, or the model file's.
const ModelInfo& trace_model(const TraceArguments& a) {
  if (a.model_file.empty()) {
    if (a.model.empty()) throw InputError("trace: give a model (see `odeatlas models`) or --model-file");
    return find_model(a.model);
  }
  const ModelInfo& m = load_runtime_model(read_model_file(a.model_file));
  if (!a.model.empty() && a.model != model_display_name(m.name))
    throw InputError("trace: the model of " + a.model_file + " is '" + model_display_name(m.name) + "', not '" + a.model + "'");
  return m;
}

TraceRequest build_request(const TraceArguments& a, const ModelInfo& model) {
  TraceRequest rq;
  rq.model = model.name;
  rq.steps = a.steps;
  if (a.max_rows <= 0) throw InputError("--max-rows must be positive");
  rq.max_rows = a.max_rows;

  rq.y0 = parse_list(a.y0, "--y0");
  if (static_cast<int>(rq.y0.size()) != model.dimension)
    throw InputError(fmt::format("--y0 has {} values but model {} has dimension {} (y1..y{})", rq.y0.size(),
                                 model.name, model.dimension, model.dimension));

  rq.params = model.default_parameters();
  for (const std::string& s : a.sets) {
    const auto [name, value] = split_assignment(s, "--set");
    const int index = model.parameter_index(name);
    rq.params[static_cast<std::size_t>(index)] = parse_finite(value, "--set " + name);
    model.check_parameter(index, rq.params[static_cast<std::size_t>(index)]);
  }

  SolverOptions& o = rq.solver;
  o.method = a.method;
  o.rtol = parse_list(a.rtol, "--rtol");
  o.atol = parse_list(a.atol, "--atol");
  for (const std::string& s : a.solver_settings) {
    const auto [key, value] = split_assignment(s, "--solver");
    set_solver_key(o, key, parse_finite(value, "--solver " + key));
  }
  if (a.dt) {
    if (!(*a.dt > 0) || !std::isfinite(*a.dt)) throw InputError("--dt must be a positive finite number");
    o.fixed_step = *a.dt;
  }
  validate_solver_options(o, model.dimension);

  Protocol& p = rq.protocol;
  p.t0 = 0.0;
  for (const std::string& s : a.max_events) {
    if (p.stop_event >= 0) throw InputError("--max-events may be given once");
    const auto [event, count] = split_assignment(s, "--max-events");
    p.stop_event = model.event_index(event);
    p.stop_count = parse_count(count, "--max-events " + event);
  }
  if (a.section_period) {
    if (!(*a.section_period > 0) || !std::isfinite(*a.section_period))
      throw InputError("--section-period must be a positive finite number");
    if (a.transient < 0) throw InputError("--transient must be >= 0");
    if (!a.samples || *a.samples <= 0) throw InputError("--section-period needs --samples M (M >= 1)");
    p.section_period = *a.section_period;
    p.transient_periods = static_cast<int>(a.transient);
    p.recorded_periods = static_cast<int>(*a.samples);
  } else if (a.samples || a.transient != 0) {
    throw InputError("--samples and --transient need --section-period");
  }
  if (a.t_end) {
    if (!std::isfinite(*a.t_end) || !(*a.t_end > p.t0)) throw InputError("--t-end must be a finite time > 0");
    p.t_end = *a.t_end;
  } else if (p.section_period > 0) {
    p.t_end = p.section_time(p.transient_periods + p.recorded_periods);
  } else if (p.stop_event >= 0) {
    p.t_end = HUGE_VAL;
  } else {
    throw InputError("give --t-end, a section protocol (--section-period, --samples) or --max-events");
  }
  return rq;
}

}  // namespace

int run_trace(const TraceArguments& a, std::ostream& out, std::ostream& err) {
  const ModelInfo& model = trace_model(a);
  const TraceRequest rq = build_request(a, model);
  auto backend = make_backend(backend_for_model(a.backend, model.name));
  spdlog::debug("trace {} with {} on the {} backend", model.name, rq.solver.method, backend->name());
  const TraceResult r = backend->trace(rq);

  const int N = model.dimension;
  std::string header = "kind,t";
  for (int i = 1; i <= N; ++i) header += ",y" + std::to_string(i);
  out << header << "\n";
  for (std::size_t row = 0; row < r.kinds.size(); ++row) {
    const int k = r.kinds[row];
    const char* kind = k >= 0 ? model.events[static_cast<std::size_t>(k)].name
                       : k == trace_step ? "step" : k == trace_section ? "section" : "end";
    std::string line = fmt::format("{},{:.17g}", kind, r.rows[row * (N + 1)]);
    for (int i = 1; i <= N; ++i) line += fmt::format(",{:.17g}", r.rows[row * (N + 1) + i]);
    out << line << "\n";
  }
  err << fmt::format("status: {} (t = {:.17g}, accepted steps {}, rejected {}, rhs evaluations {}, backend {})\n",
                     status_name(static_cast<Status>(r.status)), r.kinds.empty() ? 0.0 : r.rows[(r.kinds.size() - 1) * (N + 1)],
                     r.accepted, r.rejected, r.rhs_evaluations, backend->name());
  if (r.rows_produced > static_cast<long long>(r.kinds.size())) {
    err << fmt::format("odeatlas: error: the trace has {} rows, more than --max-rows {}; the end is cut\n",
                       r.rows_produced, a.max_rows);
    return 1;
  }
  return 0;
}

}  // namespace odeatlas

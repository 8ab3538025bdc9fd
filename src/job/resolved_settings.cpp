#include "src/job/resolved_settings.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "src/backends/watched_events.hpp"
#include "src/fields/field_table.hpp"
#include "src/model_catalog.hpp"
#include "src/scan/counter_rng.hpp"
#include "src/util/hash.hpp"
#include "src/util/source_hashes.hpp"

namespace odeatlas {

namespace {

/// The shortest decimal that reads back as exactly x (fmt's default for doubles).
std::string exact(double x) { return fmt::format("{}", x); }

/// The values, each as `format` writes it, joined by commas.
template <class Format>
std::string joined(const std::vector<double>& v, Format format) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ",") + format(x);
  return s;
}

std::map<std::string, std::string> words(const std::string& description) {
  std::map<std::string, std::string> out;
  std::istringstream in(description);
  std::string word;
  while (in >> word) {
    const std::size_t eq = word.find('=');
    out[word.substr(0, eq)] = eq == std::string::npos ? "" : word.substr(eq + 1);
  }
  return out;
}

}  // namespace

std::string solver_description(const SolverOptions& o, bool six_decimals) {
  const auto list = [six_decimals](const std::vector<double>& v) {
    return six_decimals ? joined(v, [](double x) { return std::to_string(x); }) : joined(v, exact);
  };
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "method=%s rtol=%s atol=%s fixed_step=%g safety=%g min_growth=%g max_growth=%g min_step=%g "
                "max_step=%g initial_step=%g max_steps=%lld event_time_tolerance=%g event_surface_tolerance=%g "
                "event_probes=%d chatter_interval=%g chatter_count=%d",
                o.method.c_str(), list(o.rtol).c_str(), list(o.atol).c_str(), o.fixed_step, o.control.safety,
                o.control.min_growth, o.control.max_growth, o.control.min_step, o.control.max_step,
                o.control.initial_step, o.max_steps, o.events.time_tolerance, o.events.surface_tolerance,
                o.events.probes, o.events.chatter_interval, o.events.chatter_count);
  // Named only when single (the default since 2026-12-22): an atlas of the double form, all
  // before it, keeps the words it was made with.
  return std::string(buf) + (o.control.double_precision_factor ? "" : " step_factor=single");
}

namespace {

/// The events the job's batches look for (watched_events), bit e for event e of its model.
unsigned job_watched_events(const Job& job) {
  const std::vector<EventSpec>& events = find_model(job.model).events;
  return watched_events(events.data(), static_cast<int>(events.size()), job.solver, field_outputs(job.fields), job.protocol);
}

}  // namespace

SolverOptions resolved_solver(const Job& job) {
  SolverOptions o = job.solver;
  const std::vector<EventSpec>& events = find_model(job.model).events;
  o.events.probes = resolved_event_probes(o, events.data(), static_cast<int>(events.size()), job_watched_events(job));
  return o;
}

std::string resolved_settings(const Job& job) {
  const SolverOptions o = resolved_solver(job);
  const Protocol& p = job.protocol;
  const EarlyStop& e = p.early_stop;
  std::ostringstream s;
  s << "method=" << o.method << " rtol=" << joined(o.rtol, exact) << " atol=" << joined(o.atol, exact)
    << " fixed_step=" << exact(o.fixed_step) << " safety=" << exact(o.control.safety)
    << " min_growth=" << exact(o.control.min_growth) << " max_growth=" << exact(o.control.max_growth)
    << " min_step=" << exact(o.control.min_step) << " max_step=" << exact(o.control.max_step)
    << " initial_step=" << exact(o.control.initial_step) << " max_steps=" << o.max_steps
    << " event_time_tolerance=" << exact(o.events.time_tolerance)
    << " event_surface_tolerance=" << exact(o.events.surface_tolerance) << " event_probes=" << o.events.probes
    << " chatter_interval=" << exact(o.events.chatter_interval) << " chatter_count=" << o.events.chatter_count
    << (o.control.double_precision_factor ? "" : " step_factor=single") << " t0=" << exact(p.t0) << " t_end=" << exact(p.t_end) << " section_period=" << exact(p.section_period)
    << " global_section=" << job.global_section << " transient_periods=" << p.transient_periods
    << " recorded_periods=" << p.recorded_periods << " stop_event=" << p.stop_event << " stop_count=" << p.stop_count
    << " early_stop_window=" << e.window << " early_stop_max_period=" << e.max_period
    << " early_stop_tolerance=" << exact(e.tolerance) << " early_stop_recorded=" << e.recorded
    << " early_stop_lyapunov_tolerance=" << exact(e.lyapunov_tolerance) << " section_points=" << job.section_points
    << " max_period=" << job.max_period << " period_tolerance=" << exact(job.period_tolerance)
    << " winding_hysteresis=" << exact(job.winding_hysteresis);
  if (std::find(job.fields.begin(), job.fields.end(), Field::lyapunov) != job.fields.end())  // other jobs do not use it
    s << " tangent_tolerance=" << exact(resolved_tangent_tolerance(job.solver, static_cast<int>(job.initial_state.size())));
  // Named only when some are left out: where every event is watched, the words (and so the
  // resume of an atlas from a build before the choice existed) stay as they were.
  const std::vector<EventSpec>& events = find_model(job.model).events;
  const unsigned watched = job_watched_events(job);
  std::string unwatched;
  for (std::size_t e = 0; e < events.size(); ++e)
    if (!((watched >> e) & 1u)) unwatched += (unwatched.empty() ? "" : ",") + std::string(events[e].name);
  if (!unwatched.empty()) s << " unwatched_events=" << unwatched;
  return s.str();
}

std::string resolved_problem(const Job& job) {
  const ModelInfo& model = find_model(job.model);
  std::ostringstream s;
  s << "model=" << job.model << " model_source=" << model_source_hash(job.model) << " numerical_core=" << numerical_core_hash()
    << " fp_build=" << floating_point_build();
  for (std::size_t i = 0; i < job.parameters.size() && i < model.parameters.size(); ++i)
    s << " parameter." << model.parameters[i].name << "=" << exact(job.parameters[i]);
  for (std::size_t i = 0; i < job.initial_state.size(); ++i) s << " initial_state.y" << i + 1 << "=" << exact(job.initial_state[i]);
  for (const Axis& a : job.axes) {
    std::string values;
    for (const auto& column : a.values) values += joined(column, exact) + ";";
    s << " axis." << a.label << "=" << a.size() << ":" << fnv1a_hex(values);
  }
  if (job.ensemble.present) {
    std::string probe;  // the generator's first states: a change of the generator shows here
    for (const Ensemble::Range& r : job.ensemble.ranges)
      for (std::uint64_t p = 0; p < 16; ++p)
        probe += exact(r.low + (r.high - r.low) * counter_uniform(job.ensemble.seed, p, static_cast<std::uint64_t>(r.component))) + ",";
    s << " ensemble=" << job.ensemble.count << ":" << job.ensemble.seed << " ensemble_states=" << fnv1a_hex(probe);
  }
  return s.str();
}

std::string settings_difference(const std::string& atlas, const std::string& current) {
  const auto a = words(atlas), c = words(current);
  std::set<std::string> keys;
  for (const auto& kv : a) keys.insert(kv.first);
  for (const auto& kv : c) keys.insert(kv.first);
  std::string out;
  for (const std::string& key : keys) {
    const auto ia = a.find(key), ic = c.find(key);
    const std::string va = ia == a.end() ? "(none)" : ia->second, vc = ic == c.end() ? "(none)" : ic->second;
    if (va != vc) out += (out.empty() ? "" : "; ") + key + ": atlas " + va + ", this build " + vc;
  }
  return out;
}

}  // namespace odeatlas

// Reads a job file (TOML, via toml++) with `--set key=value` overrides into a checked Job.
#include "src/job/job_parser.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>

#include <cmath>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "src/equations/equation_info.hpp"
#include "src/equations/model_header.hpp"
#include "src/job/equation_table.hpp"
#include "src/job/refine_table.hpp"
#include "src/job/job_limits.hpp"
#include "src/job/toml_reader.hpp"
#include "src/model_catalog.hpp"
#include "src/runtime/runtime_models.hpp"
#include "src/solver_keys.hpp"
#include "src/util/errors.hpp"
#include "src/util/hash.hpp"
#include "src/util/rational.hpp"

namespace odeatlas {

namespace {

/// Records `origin_name` as where `n` and everything inside it came from.
void mark_origin(const toml::node& n, const std::string& origin_name, OverrideOrigins& origins) {
  origins[&n] = origin_name;
  if (const auto* t = n.as_table())
    for (const auto& [key, child] : *t) mark_origin(child, origin_name, origins);
  if (const auto* a = n.as_array())
    for (const toml::node& child : *a) mark_origin(child, origin_name, origins);
}

/// Applies one `--set path.to.key=value` to the tree; the value is read as TOML (so
/// `--set axes.0.linspace=[0,1,5]` works) and, failing that, taken as a string. Errors name
/// `origin_name`, and so do later errors about any node it made (recorded in `origins`).
void apply_override(toml::table& root, const std::string& assignment, const std::string& origin_name,
                    OverrideOrigins& origins) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError(origin_name + ": expected key=value (e.g. solver.rtol=1e-9)");
  const std::string path = assignment.substr(0, eq), value = assignment.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("value = " + value, origin_name);
  } catch (const toml::parse_error&) {
    parsed = toml::parse("value = \"\"", origin_name);  // a bare word: the string itself
    parsed.get("value")->as_string()->get() = value;
  }
  toml::node& v = *parsed.get("value");

  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty()) throw InputError(origin_name + ": empty component in key '" + path + "'");
    parts.push_back(p);
  }
  toml::node* at = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    if (auto* t = at->as_table()) {
      if (!t->contains(parts[i])) {
        t->insert(parts[i], toml::table{});
        origins[t->get(parts[i])] = origin_name;
      }
      at = t->get(parts[i]);
    } else if (auto* a = at->as_array()) {
      char* end = nullptr;
      const long idx = std::strtol(parts[i].c_str(), &end, 10);
      if (*end != '\0' || idx < 0 || static_cast<std::size_t>(idx) >= a->size())
        throw InputError(origin_name + ": '" + parts[i] + "' is not an index of " + std::to_string(a->size()) + " entries");
      at = a->get(static_cast<std::size_t>(idx));
    } else {
      throw InputError(origin_name + ": '" + parts[i] + "' is not a table or array");
    }
  }
  const std::string& last = parts.back();
  const toml::node* placed = nullptr;
  v.visit([&](auto&& concrete) {
    if (auto* t = at->as_table()) {
      t->insert_or_assign(last, concrete);
      placed = t->get(last);
    } else if (auto* a = at->as_array()) {
      char* end = nullptr;
      const long idx = std::strtol(last.c_str(), &end, 10);
      if (*end != '\0' || idx < 0 || static_cast<std::size_t>(idx) >= a->size())
        throw InputError(origin_name + ": '" + last + "' is not an index of " + std::to_string(a->size()) + " entries");
      a->replace(a->cbegin() + idx, concrete);
      placed = a->get(static_cast<std::size_t>(idx));
    } else {
      throw InputError(origin_name + ": the key's parent is not a table or array");
    }
  });
  mark_origin(*placed, origin_name, origins);
}

AxisTarget resolve_target(const ModelInfo& model, const std::string& name) {
  for (int i = 0; i < model.dimension; ++i)
    if (name == "y" + std::to_string(i + 1) || name == model.state_name(i)) return {AxisTarget::state, i, name};
  for (std::size_t i = 0; i < model.parameters.size(); ++i)
    if (name == model.parameters[i].name) return {AxisTarget::parameter, static_cast<int>(i), name};
  std::string known;
  for (const ParameterSpec& p : model.parameters) known += std::string(known.empty() ? "" : ", ") + p.name;
  throw InputError("'" + name + "' is neither a parameter of " + model_display_name(model.name) + " (" + known +
                   ") nor a state component (" + model.component_names() + ")");
}

std::vector<double> spaced(const Reader& r, const toml::node& n, const std::string& key, bool logarithmic) {
  const std::vector<double> v = r.numbers(n, key);
  if (v.size() != 3) r.fail(n, key, "expected [start, stop, count]");
  const double count = v[2];
  if (count < 1 || count != std::floor(count))
    r.fail(n, key, fmt::format("count must be a whole number >= 1, got {}", count));
  if (count > max_axis_values)
    r.fail(n, key, fmt::format("count {:.0f} is above {:.0e}, the most values an axis holds (every rank keeps them in memory; "
                               "the problems of a job are limited by their product, docs/jobs.md)", count, max_axis_values));
  const long long m = static_cast<long long>(count);
  std::vector<double> out;
  for (long long i = 0; i < m; ++i) {
    const double x = m == 1 ? v[0] : v[0] + (v[1] - v[0]) * double(i) / double(m - 1);
    out.push_back(logarithmic ? std::pow(10.0, x) : x);
  }
  if (!out.empty()) out.back() = logarithmic ? std::pow(10.0, m == 1 ? v[0] : v[1]) : (m == 1 ? v[0] : v[1]);
  for (std::size_t i = 0; i < out.size(); ++i)
    if (!std::isfinite(out[i]))
      r.fail(n, key, fmt::format("value {} of {} is {}{}", i, m, out[i],
                                 logarithmic ? " (logspace takes exponents of 10: [-1, 2, 4] is 0.1 .. 100)" : ""));
  return out;
}

Axis parse_axis(const Reader& r, const toml::table& t, const std::string& key, const ModelInfo& model) {
  r.only(t, key + ".", {"name", "names", "linspace", "logspace", "values", "unit"});
  Axis axis;
  const bool one = t.contains("name"), many = t.contains("names");
  if (one == many) r.fail(t, key, "give exactly one of name = \"...\" or names = [...] (a zipped axis)");
  std::vector<std::string> names;
  if (one) names.push_back(r.string(*t.get("name"), key + ".name"));
  else
    for (const auto& n : r.array(*t.get("names"), key + ".names")) names.push_back(r.string(n, key + ".names"));
  if (names.empty()) r.fail(t, key + ".names", "is empty");
  const toml::node& name_node = one ? *t.get("name") : *t.get("names");
  for (const std::string& n : names) {
    if (const std::string why = reserved_atlas_name(n); !why.empty())
      r.fail(name_node, key + (one ? ".name" : ".names"), "'" + n + "' cannot name a scan axis: " + why);
    axis.targets.push_back(r.located(name_node, key + (one ? ".name" : ".names"), [&] { return resolve_target(model, n); }));
    axis.label += (axis.label.empty() ? "" : "+") + n;
  }
  const int kinds = int(t.contains("linspace")) + int(t.contains("logspace")) + int(t.contains("values"));
  if (kinds != 1) r.fail(t, key, "give exactly one of linspace, logspace or values");
  axis.values.resize(names.size());
  if (const toml::node* v = t.get("values")) {
    const toml::array& a = r.array(*v, key + ".values");
    if (a.empty()) r.fail(*v, key + ".values", "is empty");
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string ik = key + ".values[" + std::to_string(i) + "]";
      std::vector<double> row = names.size() == 1 && !a[i].is_array() ? std::vector<double>{r.number(a[i], ik)} : r.numbers(a[i], ik);
      if (row.size() != names.size())
        r.fail(a[i], ik, "has " + std::to_string(row.size()) + " values for " + std::to_string(names.size()) + " names");
      for (std::size_t k = 0; k < names.size(); ++k) axis.values[k].push_back(row[k]);
    }
  } else {
    if (names.size() != 1) r.fail(t, key, "a zipped axis takes values = [[...], ...]");
    const bool lg = t.contains("logspace");
    const toml::node& n = *t.get(lg ? "logspace" : "linspace");
    axis.values[0] = spaced(r, n, key + (lg ? ".logspace" : ".linspace"), lg);
    axis.spacing = lg ? Axis::Spacing::logarithmic : Axis::Spacing::linear;
  }
  for (std::size_t k = 0; k < axis.targets.size(); ++k)
    if (axis.targets[k].kind == AxisTarget::parameter)
      for (double v : axis.values[k])
        r.located(t, key, [&] { model.check_parameter(axis.targets[k].index, v); return 0; });
  return axis;
}

void parse_solver(const Reader& r, const toml::table& t, SolverOptions& o, const ModelInfo& model) {
  for (const auto& [k, v] : t) {
    const std::string key = "solver." + std::string(k.str());
    if (k == "method") {
      o.method = r.string(v, key);
      if (o.method != "rk4" && o.method != "rkck45" && o.method != "dopri5")
        r.fail(v, key, "'" + o.method + "' is not a method (rk4, rkck45, dopri5)");
    } else if (k == "rtol" || k == "atol") {
      const std::vector<double> tol = r.number_or_numbers(v, key);
      for (double x : tol)
        if (x < 0) r.fail(v, key, "tolerances must be >= 0");
      if (tol.size() != 1 && static_cast<int>(tol.size()) != model.dimension)
        r.fail(v, key, "give one value or " + std::to_string(model.dimension) + " (one per component)");
      (k == "rtol" ? o.rtol : o.atol) = tol;
    } else if (k == "dt") {
      o.fixed_step = r.number(v, key);
      if (!(o.fixed_step > 0)) r.fail(v, key, "must be > 0");
    } else {
      const double value = r.number(v, key);
      r.located(v, key, [&] { set_solver_key(o, std::string(k.str()), value); return 0; });
    }
  }
  r.located(t, "solver", [&] { validate_solver_options(o, model.dimension); return 0; });
}

/// protocol.early_stop and its settings; the window's default (4 output.max_period) is filled
/// in by finish_early_stop once the output table is read.
void parse_early_stop(const Reader& r, const toml::table& t, Protocol& p) {
  const toml::node* on = t.get("early_stop");
  if (!on || !r.boolean(*on, "protocol.early_stop")) {
    for (const char* k : {"early_stop_tolerance", "early_stop_window", "early_stop_recorded", "early_stop_lyapunov_tolerance"})
      if (auto* n = t.get(k)) r.fail(*n, std::string("protocol.") + k, "needs protocol.early_stop = true");
    return;
  }
  if (!(p.section_period > 0)) r.fail(*on, "protocol.early_stop", "needs protocol.section_period (it compares section points)");
  if (t.contains("stop_event")) r.fail(*on, "protocol.early_stop", "cannot be combined with protocol.stop_event");
  EarlyStop& e = p.early_stop;
  e.window = -1;
  if (auto* n = t.get("early_stop_window")) e.window = static_cast<int>(r.integer(*n, "protocol.early_stop_window", 2, 100000));
  if (auto* n = t.get("early_stop_tolerance")) {
    e.tolerance = r.number(*n, "protocol.early_stop_tolerance");
    if (!(e.tolerance > 0)) r.fail(*n, "protocol.early_stop_tolerance", "must be > 0");
  }
  if (auto* n = t.get("early_stop_lyapunov_tolerance")) {
    e.lyapunov_tolerance = r.number(*n, "protocol.early_stop_lyapunov_tolerance");
    if (!(e.lyapunov_tolerance > 0)) r.fail(*n, "protocol.early_stop_lyapunov_tolerance", "must be > 0");
  }
  if (auto* n = t.get("early_stop_recorded"))
    e.recorded = static_cast<int>(r.integer(*n, "protocol.early_stop_recorded", 1, 1000000000));
}

void finish_early_stop(Job& job) {
  EarlyStop& e = job.protocol.early_stop;
  if (e.window == 0) return;
  if (e.window < 0) e.window = 4 * job.max_period;
  e.max_period = std::min(job.max_period, e.window / 2);  // a period p needs 2p points to show
}

void parse_protocol(const Reader& r, const toml::table& t, Job& job, const ModelInfo& model) {
  Protocol& p = job.protocol;
  r.only(t, "protocol.", {"t0", "t_end", "section_period", "transient_periods", "recorded_periods", "stop_event", "stop_count",
                          "early_stop", "early_stop_tolerance", "early_stop_window", "early_stop_recorded",
                          "early_stop_lyapunov_tolerance"});
  if (auto* n = t.get("t0")) p.t0 = r.number(*n, "protocol.t0");
  if (auto* n = t.get("section_period")) {
    if (n->is_string()) {
      if (r.string(*n, "protocol.section_period") != "global")
        r.fail(*n, "protocol.section_period", "expected a number or \"global\"");
      if (!model.second_period) r.fail(*n, "protocol.section_period", "model " + model.name + " has no global period");
      if (t.contains("t_end")) r.fail(*t.get("t_end"), "protocol.t_end", "not allowed with a global section period");
      job.global_section = true;
      p.section_period = 1.0;  // per problem; checked once the axes are known
    } else {
      p.section_period = r.number(*n, "protocol.section_period");
    }
    if (!(p.section_period > 0)) r.fail(*n, "protocol.section_period", "must be > 0");
    p.transient_periods = 0;
    if (auto* m = t.get("transient_periods"))
      p.transient_periods = static_cast<int>(r.integer(*m, "protocol.transient_periods", 0, 1000000000));
    const toml::node* m = t.get("recorded_periods");
    if (!m) r.fail(t, "protocol.recorded_periods", "is required with section_period");
    p.recorded_periods = static_cast<int>(r.integer(*m, "protocol.recorded_periods", 1, 1000000000));
    p.t_end = p.section_time(p.transient_periods + p.recorded_periods);
  } else {
    for (const char* k : {"transient_periods", "recorded_periods"})
      if (auto* n = t.get(k)) r.fail(*n, std::string("protocol.") + k, "needs protocol.section_period");
  }
  if (auto* n = t.get("stop_event")) {
    const std::string e = r.string(*n, "protocol.stop_event");
    p.stop_event = r.located(*n, "protocol.stop_event", [&] { return model.event_index(e); });
    const toml::node* c = t.get("stop_count");
    p.stop_count = c ? r.integer(*c, "protocol.stop_count", 1, 1000000000000LL) : 1;
  } else if (auto* c = t.get("stop_count")) {
    r.fail(*c, "protocol.stop_count", "needs protocol.stop_event");
  }
  parse_early_stop(r, t, p);
  if (auto* n = t.get("t_end")) {
    p.t_end = r.number(*n, "protocol.t_end");
    if (!(p.t_end > p.t0)) r.fail(*n, "protocol.t_end", "must be greater than t0");
  } else if (!(p.section_period > 0)) {
    r.fail(t, "protocol.t_end", "is required (the time limit) unless section_period is given");
  }
}

}  // namespace

namespace {

/// The job's model: a built-in one by name (`model`), or one compiled at run time from a model
/// header, `model_file` (relative to the job file). The canonical text keeps a model file's
/// text as `model_source` and its path as `model_origin`, so that an atlas holds the model it
/// was made with, and a job whose model file changed is another job.
/// A [model] table: its description, for checking the rest of the job against; the job
/// compiles it once all of it is checked (compile_equations). The canonical text keeps the
/// table itself.
const ModelInfo& equation_model(const toml::table& root, const Reader& r, std::optional<equations::EquationModel>& equations) {
  for (const char* k : {"model_file", "model_source"})
    if (const toml::node* n = root.get(k)) r.fail(*n, k, "and a [model] table both given; a job has one model");
  equations = read_equation_table(r, *root.get("model")->as_table());
  if (const toml::node* n = root.get("specialize")) r.boolean(*n, "specialize");
  return equations::describe_equations(*equations);
}

/// The checked job's [model], written as a model header (its fixed parameters compiled in with
/// `specialize = true`) and compiled, or loaded from the cache.
void compile_equations(const toml::table& root, const Reader& r, const std::string& source,
                       const equations::EquationModel& m, Job& job) {
  equations::Specialization special;
  if (const toml::node* n = root.get("specialize"); n && n->value_or(false)) {
    for (std::size_t i = 0; i < m.parameters.size(); ++i) special.fixed.push_back(job.parameters[i]);
    for (const Axis& a : job.axes)
      for (const AxisTarget& t : a.targets)
        if (t.kind == AxisTarget::parameter) special.fixed[static_cast<std::size_t>(t.index)].reset();
  }
  const ModelSource text{equations::model_header(m, special), source + " [model]"};
  const ModelInfo& model = *r.located(*root.get("model"), "model", [&] { return &load_runtime_model(text); });
  job.model = model.name;
  job.model_source = text.text;
}

const ModelInfo& job_model(toml::table& root, const Reader& r, const std::string& source, Job& job,
                           std::optional<equations::EquationModel>& equations) {
  const toml::node* model_node = root.get("model");
  if (model_node && model_node->is_table()) return equation_model(root, r, equations);
  if (const toml::node* n = root.get("specialize"))
    r.fail(*n, "specialize", "needs a [model] table (the parameters of a model header are its members; odeatlas compiles in "
                             "only those of equations it wrote)");
  const toml::node* file_node = root.get("model_file");
  const toml::node* source_node = root.get("model_source");
  if (!file_node && !source_node) {
    if (!model_node) throw InputError(source + ": model: is required (see `odeatlas models`), or model_file");
    job.model = r.string(*model_node, "model");
    return *r.located(*model_node, "model", [&] { return &find_model(job.model); });
  }
  if (file_node && source_node) r.fail(*source_node, "model_source", "and model_file both given; a job has one model");
  ModelSource text;
  const toml::node& given = file_node ? *file_node : *source_node;
  const std::string key = file_node ? "model_file" : "model_source";
  if (file_node) {
    std::filesystem::path path = r.string(*file_node, "model_file");
    if (path.is_relative()) path = std::filesystem::path(source).parent_path() / path;
    text = r.located(*file_node, key, [&] { return read_model_file(path.lexically_normal().string()); });
  } else {
    text.text = r.string(*source_node, "model_source");
    const toml::node* origin = root.get("model_origin");
    text.origin = origin ? r.string(*origin, "model_origin") + " (kept in " + source + ")" : source + " (model_source)";
  }
  const ModelInfo& model = *r.located(given, key, [&] { return &load_runtime_model(text); });
  const std::string name = model_display_name(model.name);
  if (model_node && r.string(*model_node, "model") != name)
    r.fail(*model_node, "model", "is '" + r.string(*model_node, "model") + "' but the model of " + text.origin + " is '" + name + "'");
  if (file_node) {
    const std::string origin = text.origin;
    root.erase("model_file");
    root.insert_or_assign("model_source", text.text);
    root.insert_or_assign("model_origin", origin);
  }
  root.insert_or_assign("model", name);
  job.model = model.name;
  job.model_source = text.text;
  return model;
}

}  // namespace

Job parse_job(const std::string& text, const std::string& source, const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const std::string what(e.description()), where = source + ":" + std::to_string(e.source().begin.line) + ": ";
    // A key given twice (a parameter of a [model] named twice, say) is common enough to say so plainly.
    const std::size_t redefine = what.find("cannot redefine existing");
    const std::size_t open = what.find('\'', redefine), close = what.rfind('\'');
    if (redefine != std::string::npos && open != std::string::npos && close > open)
      throw InputError(where + what.substr(open + 1, close - open - 1) + ": is given twice (a key names one thing once)");
    throw InputError(where + "not valid TOML: " + what);
  }
  OverrideOrigins origins;
  for (const std::string& o : overrides) {
    // The job is named too: `bench` applies the same overrides to several jobs.
    const std::string origin_name = "--set " + o + " (on " + source + ")";
    try {
      apply_override(root, o, origin_name, origins);
    } catch (const toml::parse_error& e) {
      throw InputError(origin_name + ": " + std::string(e.description()));
    }
  }
  const Reader r(source, origins);
  r.only(root, "", {"model", "model_file", "model_source", "model_origin", "specialize", "title", "description", "parameters", "initial_state", "axes", "ensemble", "solver", "protocol", "output", "bench", "refine"});
  Job job;
  job.source = source;
  if (auto* n = root.get("title")) job.title = r.string(*n, "title");
  if (auto* n = root.get("description")) job.description = r.string(*n, "description");

  std::optional<equations::EquationModel> equations;
  const ModelInfo& model = job_model(root, r, source, job, equations);
  const toml::node* model_node = root.get("model");
  job.parameters = model.default_parameters();
  job.initial_state.assign(static_cast<std::size_t>(model.dimension), 0.0);

  if (auto* n = root.get("parameters")) {
    for (const auto& [k, v] : r.table(*n, "parameters")) {
      const std::string key = "parameters." + std::string(k.str());
      const int i = r.located(v, key, [&] { return model.parameter_index(std::string(k.str())); });
      job.parameters[static_cast<std::size_t>(i)] = r.number(v, key);
      r.located(v, key, [&] { model.check_parameter(i, job.parameters[static_cast<std::size_t>(i)]); return 0; });
    }
  }
  if (auto* n = root.get("initial_state")) {
    for (const auto& [k, v] : r.table(*n, "initial_state")) {
      const std::string key = "initial_state." + std::string(k.str());
      const int i = r.located(v, key, [&] { return model.component_index(std::string(k.str())); });
      job.initial_state[static_cast<std::size_t>(i)] = r.number(v, key);
    }
  }
  std::set<std::string> varied;
  if (auto* n = root.get("axes")) {
    const toml::array& axes = r.array(*n, "axes");
    for (std::size_t i = 0; i < axes.size(); ++i) {
      const std::string key = "axes[" + std::to_string(i) + "]";
      Axis a = parse_axis(r, r.table(axes[i], key), key, model);
      for (const AxisTarget& t : a.targets)
        if (!varied.insert(t.name).second) r.fail(axes[i], key, "'" + t.name + "' is already varied by another axis");
      job.axes.push_back(std::move(a));
    }
  }
  if (auto* n = root.get("ensemble")) {
    const toml::table& t = r.table(*n, "ensemble");
    r.only(t, "ensemble.", {"count", "seed", "ranges"});
    job.ensemble.present = true;
    const toml::node* c = t.get("count");
    if (!c) r.fail(t, "ensemble.count", "is required");
    job.ensemble.count = r.integer(*c, "ensemble.count", 1, 1000000000);
    if (auto* s = t.get("seed")) job.ensemble.seed = static_cast<std::uint64_t>(r.integer(*s, "ensemble.seed", 0, INT64_MAX));
    if (auto* rg = t.get("ranges")) {
      for (const auto& [k, v] : r.table(*rg, "ensemble.ranges")) {
        const std::string key = "ensemble.ranges." + std::string(k.str());
        const int comp = r.located(v, key, [&] { return model.component_index(std::string(k.str())); });
        if (varied.count(std::string(k.str()))) r.fail(v, key, "is already varied by an axis");
        const std::vector<double> lh = r.numbers(v, key);
        if (lh.size() != 2 || !(lh[0] <= lh[1])) r.fail(v, key, "expected [low, high] with low <= high");
        job.ensemble.ranges.push_back({comp, lh[0], lh[1]});
      }
    }
  }
  if (auto* n = root.get("solver")) parse_solver(r, r.table(*n, "solver"), job.solver, model);
  else validate_solver_options(job.solver, model.dimension);
  if (auto* n = root.get("protocol")) parse_protocol(r, r.table(*n, "protocol"), job, model);
  else throw InputError(source + ": protocol: is required (t_end, or a section protocol)");
  // Parameter relations (and the global period) for the fixed values and every axis point.
  {
    auto check = [&](const std::vector<double>& values) {
      model.check_parameters(values);
      if (job.global_section) global_period(model.second_period(values.data()), "the forcing period ratio");
    };
    const toml::node& where = root.get("parameters") ? *root.get("parameters") : *model_node;
    r.located(where, "parameters", [&] { check(job.parameters); return 0; });
    const toml::array* axes_nodes = root.get("axes") ? root.get("axes")->as_array() : nullptr;
    for (std::size_t a = 0; a < job.axes.size(); ++a) {
      const Axis& axis = job.axes[a];
      for (long long i = 0; i < axis.size(); ++i) {
        std::vector<double> values = job.parameters;
        for (std::size_t k = 0; k < axis.targets.size(); ++k)
          if (axis.targets[k].kind == AxisTarget::parameter)
            values[static_cast<std::size_t>(axis.targets[k].index)] = axis.values[k][static_cast<std::size_t>(i)];
        r.located((*axes_nodes)[a], "axes[" + std::to_string(a) + "]", [&] { check(values); return 0; });
      }
    }
  }

  if (auto* n = root.get("bench")) {
    const toml::table& t = r.table(*n, "bench");
    r.only(t, "bench.", {"projects"});
    if (auto* k = t.get("projects")) {
      const std::string full = r.string(*k, "bench.projects");
      if (full.empty()) r.fail(*k, "bench.projects", "must name a job file");
      job.projects = (std::filesystem::path(source).parent_path() / full).lexically_normal().string();
    }
  }

  job.fields = {Field::status, Field::y_end};
  for (int i = 0; i < model.dimension; ++i) job.components.push_back(i);
  if (auto* n = root.get("output")) {
    const toml::table& t = r.table(*n, "output");
    r.only(t, "output.", {"fields", "components", "tile_size", "section_points", "max_period", "period_tolerance",
                          "winding_hysteresis"});
    if (auto* k = t.get("section_points")) job.section_points = static_cast<int>(r.integer(*k, "output.section_points", 1, 1000000));
    if (auto* k = t.get("max_period")) job.max_period = static_cast<int>(r.integer(*k, "output.max_period", 1, 1000));
    if (auto* k = t.get("winding_hysteresis")) {
      job.winding_hysteresis = r.number(*k, "output.winding_hysteresis");
      if (!(job.winding_hysteresis > 0)) r.fail(*k, "output.winding_hysteresis", "must be > 0");
    }
    if (auto* k = t.get("period_tolerance")) {
      job.period_tolerance = r.number(*k, "output.period_tolerance");
      if (!(job.period_tolerance > 0)) r.fail(*k, "output.period_tolerance", "must be > 0");
    }
    if (auto* f = t.get("fields")) {
      job.fields.clear();
      for (const auto& item : r.array(*f, "output.fields")) {
        const std::string name = r.string(item, "output.fields");
        const FieldSpec* spec = find_field(name);
        if (!spec) r.fail(item, "output.fields", "unknown field '" + name + "' (known: " + field_names() + ")");
        if (std::find(job.fields.begin(), job.fields.end(), spec->field) != job.fields.end())
          r.fail(item, "output.fields", "'" + name + "' is listed twice");
        job.fields.push_back(spec->field);
        if ((spec->requires & needs_ensemble) && !job.ensemble.present)
          r.fail(item, "output.fields", "'" + name + "' compares ensemble members: it needs [ensemble]");
        if ((spec->requires & needs_sections) && !(job.protocol.section_period > 0))
          r.fail(item, "output.fields", "'" + name + "' needs protocol.section_period");
        if ((spec->requires & needs_variational) && !model.variational)
          r.fail(item, "output.fields", "'" + name + "' needs the variational equation, which " + model.name +
                                             " does not have (" + model.no_variational_reason + ")");
        if ((spec->requires & needs_events) && model.events.empty())
          r.fail(item, "output.fields", "model " + model.name + " has no events");
      }
      if (job.fields.empty()) r.fail(*f, "output.fields", "is empty");
    }
    if (auto* c = t.get("components")) {
      job.components.clear();
      for (const auto& item : r.array(*c, "output.components")) {
        const std::string name = r.string(item, "output.components");
        job.components.push_back(r.located(item, "output.components", [&] { return model.component_index(name); }));
      }
      if (job.components.empty()) r.fail(*c, "output.components", "is empty");
    }
    if (auto* s = t.get("tile_size")) job.tile_size = r.integer(*s, "output.tile_size", 1, 100000000);
    for (Field f : job.fields)
      if ((field_spec(f).requires & needs_ensemble) && job.tile_size < job.ensemble.count)
        r.fail(t, "output.tile_size", "must hold a grid point's " + std::to_string(job.ensemble.count) +
                                          " members to compare them (multistability fields)");
  }
  finish_early_stop(job);
  if (std::find(job.fields.begin(), job.fields.end(), Field::status) == job.fields.end())
    job.fields.insert(job.fields.begin(), Field::status);  // the atlas always says how each problem ended

  long double total = static_cast<long double>(job.ensemble.count);
  for (const Axis& a : job.axes) total *= static_cast<long double>(a.size());
  if (total > static_cast<long double>(max_problems))
    throw InputError(fmt::format("{}: the axes and ensemble make {:.4g} problems (their product); one atlas holds at most {:.0e}",
                                 source, static_cast<double>(total), max_problems));

  if (auto* n = root.get("refine")) {
    job.refine = read_refine_table(r, r.table(*n, "refine"), job, model);
    root.erase("refine");  // level 0's job, the same however far it is refined
  }
  if (equations) compile_equations(root, r, source, *equations, job);

  std::ostringstream canonical;
  canonical << root;
  job.text = canonical.str();
  job.hash = fnv1a_hex(job.text);
  return job;
}

Job load_job(const std::string& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a folder, not a job file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the job file");
  std::ostringstream s;
  s << in.rdbuf();
  return parse_job(s.str(), path, overrides);
}

}  // namespace odeatlas

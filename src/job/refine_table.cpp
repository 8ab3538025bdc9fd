// A job's [refine] table (see refine_table.hpp).
#include "src/job/refine_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "src/job/job_limits.hpp"

namespace odeatlas {
namespace {

/// The longest a refined axis's finest lattice may be (its indices are kept as 64-bit integers,
/// and the finest composite is drawn from them).
constexpr long long max_lattice_points = 1LL << 31;

bool categorical(const FieldSpec& s) { return s.element != Element::f64; }

int axis_index(const Reader& r, const toml::node& n, const std::string& key, const Job& job, const std::string& name) {
  std::string known;
  for (std::size_t a = 0; a < job.axes.size(); ++a) {
    if (job.axes[a].label == name) return static_cast<int>(a);
    known += (known.empty() ? "" : ", ") + job.axes[a].label;
  }
  r.fail(n, key, "'" + name + "' is not an axis of the job (" + (known.empty() ? "it has none" : "its axes: " + known) + ")");
}

RefineDriver read_driver(const Reader& r, const toml::table& t, const std::string& key, const Job& job, const ModelInfo& model) {
  r.only(t, key + ".", {"field", "component", "event", "rule", "threshold"});
  const toml::node* f = t.get("field");
  if (!f) r.fail(t, key + ".field", "is required (the field whose changes refine the scan)");
  const std::string name = r.string(*f, key + ".field");
  const FieldSpec* spec = find_field(name);
  if (!spec) r.fail(*f, key + ".field", "unknown field '" + name + "' (known: " + field_names() + ")");
  if (std::find(job.fields.begin(), job.fields.end(), spec->field) == job.fields.end())
    r.fail(*f, key + ".field", "'" + name + "' is not recorded by the job: add it to output.fields");
  RefineDriver d;
  d.field = spec->field;
  d.label = name;
  const toml::node* component = t.get("component");
  const toml::node* event = t.get("event");
  if (spec->trailing == Trailing::component) {
    if (!component) r.fail(t, key + ".component", "is required: '" + name + "' has a value per state component");
    const std::string c = r.string(*component, key + ".component");
    const int index = r.located(*component, key + ".component", [&] { return model.component_index(c); });
    const auto at = std::find(job.components.begin(), job.components.end(), index);
    if (at == job.components.end()) r.fail(*component, key + ".component", "'" + c + "' is not among output.components");
    d.trailing_index = static_cast<int>(at - job.components.begin());
    d.label += "[" + c + "]";
  } else if (spec->trailing == Trailing::event) {
    if (!event) r.fail(t, key + ".event", "is required: '" + name + "' has a value per event of the model");
    const std::string e = r.string(*event, key + ".event");
    d.trailing_index = r.located(*event, key + ".event", [&] { return model.event_index(e); });
    d.label += "[" + e + "]";
  } else if (spec->trailing != Trailing::none) {
    r.fail(*f, key + ".field", "'" + name + "' has several values per problem along " +
                                   fmt::format("{}", fmt::join(trailing_dimensions(spec->trailing), " and ")) +
                                   ": it cannot drive the refinement");
  }
  if (component && spec->trailing != Trailing::component) r.fail(*component, key + ".component", "'" + name + "' has no components");
  if (event && spec->trailing != Trailing::event) r.fail(*event, key + ".event", "'" + name + "' has no value per event");

  const std::string rule = t.get("rule") ? r.string(*t.get("rule"), key + ".rule") : std::string(categorical(*spec) ? "change" : "");
  const toml::node& rule_node = t.get("rule") ? *t.get("rule") : static_cast<const toml::node&>(t);
  const toml::node* threshold = t.get("threshold");
  if (rule.empty())
    r.fail(t, key + ".rule", "is required for the continuous field '" + name + "': jump or relative_jump, with a threshold, or sign");
  if (rule == "change") {
    if (!categorical(*spec))
      r.fail(rule_node, key + ".rule", "'change' marks any difference, for a categorical field (status, period, attractor_count, "
                                       "event counts); '" + name + "' is continuous: use jump or relative_jump with a threshold");
    if (threshold) r.fail(*threshold, key + ".threshold", "the rule 'change' takes no threshold");
    d.rule.kind = refine::MarkRule::Kind::categorical;
  } else if (rule == "jump" || rule == "relative_jump") {
    if (!threshold) r.fail(t, key + ".threshold", "is required by the rule '" + rule + "'");
    d.rule.threshold = r.number(*threshold, key + ".threshold");
    if (!(d.rule.threshold > 0)) r.fail(*threshold, key + ".threshold", "must be > 0");
    d.rule.kind = rule == "jump" ? refine::MarkRule::Kind::absolute : refine::MarkRule::Kind::relative;
  } else if (rule == "sign") {
    d.rule.threshold = threshold ? r.number(*threshold, key + ".threshold") : 0.0;
    if (!std::isfinite(d.rule.threshold)) r.fail(*threshold, key + ".threshold", "must be a finite number");
    d.rule.kind = refine::MarkRule::Kind::side;
  } else {
    r.fail(rule_node, key + ".rule", "'" + rule + "' is not a rule (change, jump, relative_jump or sign)");
  }
  return d;
}

}  // namespace

RefineSettings read_refine_table(const Reader& r, const toml::table& t, const Job& job, const ModelInfo& model) {
  r.only(t, "refine.", {"axes", "levels", "factor", "max_problems", "follow", "fields"});
  RefineSettings s;
  s.present = true;
  if (const toml::node* a = t.get("axes")) {
    const toml::array& names = r.array(*a, "refine.axes");
    if (names.size() != 2) r.fail(*a, "refine.axes", "expected the names of two of the job's axes");
    s.axis_a = axis_index(r, names[0], "refine.axes[0]", job, r.string(names[0], "refine.axes[0]"));
    s.axis_b = axis_index(r, names[1], "refine.axes[1]", job, r.string(names[1], "refine.axes[1]"));
    if (s.axis_a == s.axis_b) r.fail(*a, "refine.axes", "names the same axis twice");
    if (s.axis_a > s.axis_b) std::swap(s.axis_a, s.axis_b);
  } else if (job.axes.size() != 2) {
    r.fail(t, "refine.axes", fmt::format("is required: the job has {} axes, and refinement is over two of them", job.axes.size()));
  }
  for (int a : {s.axis_a, s.axis_b})
    if (job.axes[static_cast<std::size_t>(a)].size() < 2)
      r.fail(t.get("axes") ? *t.get("axes") : static_cast<const toml::node&>(t), "refine.axes",
             "axis '" + job.axes[static_cast<std::size_t>(a)].label + "' has one value: a refined axis needs at least two");
  const toml::node* levels = t.get("levels");
  if (!levels) r.fail(t, "refine.levels", "is required (how many levels after level 0, the scan's own grid)");
  s.levels = static_cast<int>(r.integer(*levels, "refine.levels", 1, 30));
  if (const toml::node* f = t.get("factor")) s.factor = static_cast<int>(r.integer(*f, "refine.factor", 2, 16));
  long double scale = 1;
  for (int k = 0; k < s.levels; ++k) scale *= s.factor;
  for (int a : {s.axis_a, s.axis_b}) {
    const Axis& axis = job.axes[static_cast<std::size_t>(a)];
    if ((static_cast<long double>(axis.size()) - 1) * scale + 1 > static_cast<long double>(max_lattice_points))
      r.fail(*levels, "refine.levels", fmt::format("{} levels of factor {} make axis '{}' a lattice of more than {} points", s.levels,
                                                   s.factor, axis.label, max_lattice_points));
  }
  long long level0 = job.ensemble.count;
  for (const Axis& a : job.axes) level0 *= a.size();
  if (const toml::node* m = t.get("max_problems")) {
    s.max_problems = r.integer(*m, "refine.max_problems", 1, static_cast<long long>(max_problems));
    if (s.max_problems < level0)
      r.fail(*m, "refine.max_problems", fmt::format("{} is below level 0's own {} problems", s.max_problems, level0));
  }
  if (const toml::node* f = t.get("follow")) s.follow = r.boolean(*f, "refine.follow");
  const toml::node* fields = t.get("fields");
  if (!fields) r.fail(t, "refine.fields", "is required: [[refine.fields]] with a field and its rule (docs/jobs.md)");
  const toml::array& list = r.array(*fields, "refine.fields");
  if (list.empty()) r.fail(*fields, "refine.fields", "is empty");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string key = "refine.fields[" + std::to_string(i) + "]";
    s.drivers.push_back(read_driver(r, r.table(list[i], key), key, job, model));
  }
  toml::table rules = t;
  rules.erase("levels");
  rules.erase("max_problems");
  rules.insert_or_assign("follow", s.follow);  // as it applies, written or not
  std::ostringstream text;
  text << rules;
  s.rules_text = text.str();
  return s;
}

}  // namespace odeatlas

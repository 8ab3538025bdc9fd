// The field table (see field_table.hpp).
#include "src/fields/field_table.hpp"

#include <stdexcept>

namespace odeatlas {
namespace {

constexpr unsigned sections = needs_sections, events = needs_events, variational = needs_variational, ensemble = needs_ensemble;
using O = Output;
constexpr const char* status_codes =
    "-1 not computed, 0 completed, 1 event_limit, 2 max_steps, 3 step_underflow, 4 non_finite, 5 chatter, 6 time_limit";
const OutputSet period_outputs{O::period};  // with the section ring it is detected from

std::vector<FieldSpec> make_table() {
  using E = Element;
  using T = Trailing;
  using S = Source;
  return {
      {Field::status, "status", E::i8, T::none, 0, {O::status}, S::output, O::status, false, "",
       "how each problem ended (docs/solver.md); -1: not computed", status_codes},
      {Field::t_end, "t_end", E::f64, T::none, 0, {O::final_time}, S::output, O::final_time, false, "time",
       "time at which the problem ended", nullptr},
      {Field::y_end, "y_end", E::f64, T::component, 0, {O::final_state}, S::output_components, O::final_state, false, "state",
       "final state", nullptr},
      {Field::y0, "y0", E::f64, T::component, 0, {}, S::initial_state, O::final_state, false, "state", "initial state", nullptr},
      {Field::max, "max", E::f64, T::component, 0, {O::maxima}, S::output_components, O::maxima, false, "state",
       "maximum over the recorded part (accepted steps)", nullptr},
      {Field::min, "min", E::f64, T::component, 0, {O::minima}, S::output_components, O::minima, false, "state",
       "minimum over the recorded part (accepted steps)", nullptr},
      {Field::sections, "sections", E::f64, T::section_time_component, sections, {O::sections}, S::section_points, O::sections,
       false, "state", "the last recorded section points (NaN where a problem recorded fewer)", nullptr},
      {Field::period, "period", E::i32, T::none, sections, period_outputs, S::output, O::period, false, "section periods",
       "period of the attractor on the section (1..max_period; 0: none found)", nullptr},
      {Field::attractor, "attractor", E::i32, T::none, sections | ensemble, period_outputs, S::attractor, O::period, false, "",
       "index of the member's attractor at its grid point (-1: not periodic)", nullptr},
      {Field::attractor_count, "attractor_count", E::i32, T::none, sections | ensemble, period_outputs, S::attractor_count,
       O::period, true, "1", "distinct periodic attractors among the grid point's members", nullptr},
      {Field::basin_share, "basin_share", E::f64, T::attractor_index, sections | ensemble, period_outputs, S::basin_share,
       O::period, true, "1", "share of the members on each attractor (a crude basin size; NaN past the count)", nullptr},
      {Field::collapse, "collapse", E::f64, T::collapse_value, 0, {O::collapse}, S::output_rows, O::collapse, false, "state",
       "max of y1 over the recorded part, then the min of y1 after it", nullptr},
      {Field::lyapunov, "lyapunov", E::f64, T::none, variational, {O::lyapunov}, S::output, O::lyapunov, false, "1/time",
       "largest Lyapunov exponent over the recorded part, per unit of model time", nullptr},
      {Field::event_counts, "event_counts", E::i64, T::event, events, {O::event_counts}, S::output_rows, O::event_counts, false,
       "1", "occurrences of each event", nullptr},
      {Field::event_time, "event_time", E::f64, T::none, events, {O::event_time}, S::output, O::event_time, false, "time",
       "time of the last occurrence of the stopping event (of any event without one); NaN: none", nullptr},
      {Field::event_state, "event_state", E::f64, T::component, events, {O::event_state}, S::output_components, O::event_state,
       false, "state", "state just before the affect at that occurrence (y2E of the grazing protocol)", nullptr},
      {Field::min_speed, "min_speed", E::f64, T::none, 0, {O::min_speed}, S::output, O::min_speed, false, "state/time",
       "least phase-space speed |f(t, y)| over the recorded steps (0 in the limit: the trajectory runs into an equilibrium)",
       nullptr},
      {Field::winding, "winding", E::f64, T::none, sections, {O::winding}, S::output, O::winding, false, "1/section period",
       "winding number: maxima of y1 per section period over the recorded part", nullptr},
      {Field::transient_length, "transient_length", E::i32, T::none, sections, {O::transient_length}, S::output,
       O::transient_length, false, "section periods",
       "section periods of transient run (protocol.early_stop may end it before transient_periods)", nullptr},
      {Field::accepted_steps, "accepted_steps", E::i64, T::none, 0, {O::accepted}, S::output, O::accepted, false, "1",
       "accepted steps", nullptr},
      {Field::rejected_steps, "rejected_steps", E::i64, T::none, 0, {O::rejected}, S::output, O::rejected, false, "1",
       "rejected steps", nullptr},
      {Field::rhs_evaluations, "rhs_evaluations", E::i64, T::none, 0, {O::rhs_evaluations}, S::output, O::rhs_evaluations,
       false, "1", "right-hand-side evaluations", nullptr},
      {Field::time_of_max, "time_of_max", E::f64, T::component, 0, {O::time_of_max}, S::output_components, O::time_of_max,
       false, "time", "time at which the maximum over the recorded part is reached (accepted steps; the first, if reached again)",
       nullptr},
  };
}

const char* element_name(Element e) {
  switch (e) {
    case Element::i8: return "int8";
    case Element::i32: return "int32";
    case Element::i64: return "int64";
    case Element::f64: return "float64";
  }
  return "?";
}

std::string trailing_shape(const FieldSpec& f) {
  const std::string problem = f.per_grid_point ? "grid point" : "problem";
  switch (f.trailing) {
    case Trailing::none: return problem;
    case Trailing::component: return problem + " × component";
    case Trailing::section_time_component: return problem + " × section_time × component";
    case Trailing::event: return problem + " × event";
    case Trailing::collapse_value: return problem + " × collapse_value (2)";
    case Trailing::attractor_index: return problem + " × attractor_index (members)";
  }
  return problem;
}

std::string requirements(unsigned r) {
  std::string out;
  auto add = [&](const char* what) { out += std::string(out.empty() ? "" : ", ") + what; };
  if (r & needs_sections) add("a section period");
  if (r & needs_ensemble) add("`[ensemble]`");
  if (r & needs_events) add("a model with events");
  if (r & needs_variational) add("a model with a variational equation (no events)");
  return out;
}

}  // namespace

const std::vector<FieldSpec>& field_table() {
  static const std::vector<FieldSpec> table = [] {
    std::vector<FieldSpec> t = make_table();
    for (std::size_t k = 0; k < t.size(); ++k)
      if (static_cast<std::size_t>(t[k].field) != k) throw std::logic_error("field_table is not in the order of enum Field");
    return t;
  }();
  return table;
}

const FieldSpec& field_spec(Field f) { return field_table()[static_cast<std::size_t>(f)]; }

const char* field_name(Field f) { return field_spec(f).name; }

OutputSet field_outputs(const std::vector<Field>& fields) {
  OutputSet outputs = always_recorded;
  for (Field f : fields) outputs.add(field_spec(f).outputs);
  return outputs;
}

const FieldSpec* find_field(const std::string& name) {
  for (const FieldSpec& f : field_table())
    if (name == f.name) return &f;
  return nullptr;
}

std::vector<std::string> trailing_dimensions(Trailing t) {
  switch (t) {
    case Trailing::none: return {};
    case Trailing::component: return {"component"};
    case Trailing::section_time_component: return {"section_time", "component"};
    case Trailing::event: return {"event"};
    case Trailing::collapse_value: return {"collapse_value"};
    case Trailing::attractor_index: return {"attractor_index"};
  }
  return {};
}

bool is_non_axis_dimension(const std::string& name) {
  if (name == "member" || name == "problem" || name == "point") return true;
  for (Trailing t : {Trailing::component, Trailing::section_time_component, Trailing::event, Trailing::collapse_value,
                     Trailing::attractor_index})
    for (const std::string& d : trailing_dimensions(t))
      if (d == name) return true;
  return false;
}

std::string reserved_atlas_name(const std::string& name) {
  if (find_field(name)) return "it is the name of a field";
  if (is_non_axis_dimension(name)) return "it is the name of a dimension of the atlas";
  if (name == "progress") return "it is the name of the atlas's progress group";
  if (name == "levels") return "it is the name of the atlas's group of refined levels";
  if (name == "lattice_i" || name == "lattice_j") return "it is the name of a refined level's coordinate";
  return "";
}

std::string field_names() {
  std::string out;
  for (const FieldSpec& f : field_table()) out += std::string(out.empty() ? "" : ", ") + f.name;
  return out;
}

std::vector<FieldRow> field_rows() {
  std::vector<FieldRow> rows;
  for (const FieldSpec& f : field_table())
    rows.push_back({f.name, element_name(f.element), trailing_shape(f), requirements(f.requires), f.units,
                    std::string(f.description) + (f.codes ? std::string(" (codes: ") + f.codes + ")" : "")});
  return rows;
}

namespace {

/// A Markdown table cell: its pipes escaped.
std::string cell(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

}  // namespace

std::string field_table_markdown() {
  std::string out = "| field | type | one entry per | needs | units | description |\n|---|---|---|---|---|---|\n";
  for (const FieldRow& r : field_rows())
    out += "| `" + r.name + "` | " + r.type + " | " + r.shape + " | " + cell(r.needs) + " | " + cell(r.units) + " | " +
           cell(r.description) + " |\n";
  return out;
}

}  // namespace odeatlas

// The atlas's fields: one table entry each (its name, element type, trailing dimensions, what
// it needs of the job and the model, the batch outputs it is made from, its units and its
// description). The job parser's checks, the batch request, the atlas datasets and the fields
// table of docs/jobs.md (`odeatlas fields --markdown`) are all derived from it.
#pragma once

#include <string>
#include <vector>

#include "kernels/outputs.hpp"

namespace odeatlas {

/// The per-problem (or per-grid-point) results a job may record, in the order of field_table.
enum class Field {
  status, t_end, y_end, y0, max, min, sections, period, attractor, attractor_count, basin_share, collapse, lyapunov,
  event_counts, event_time, event_state, min_speed, winding, transient_length, accepted_steps, rejected_steps,
  rhs_evaluations, time_of_max,
};

/// The dimensions an entry of a field has beyond the problem's (their coordinates in /coords).
enum class Trailing {
  none,
  component,                 ///< (component): the job's output.components
  section_time_component,    ///< (section_time, component): the last K recorded section points
  event,                     ///< (event): the model's events
  collapse_value,            ///< (collapse_value): max, min_after
  attractor_index,           ///< (attractor_index): one slot per ensemble member
};

/// What a field needs of the job and the model (a bit set).
enum Requirement : unsigned {
  needs_sections = 1u << 0,   ///< protocol.section_period
  needs_events = 1u << 1,     ///< a model with events
  needs_variational = 1u << 2,  ///< a model with a variational equation (no events)
  needs_ensemble = 1u << 3,   ///< [ensemble], with whole member sets in every tile
};

/// How the atlas takes a field's values from a tile's batch.
enum class Source {
  output,             ///< the output as it is (one row)
  output_components,  ///< the output's rows of the job's components
  output_rows,        ///< every row of the output
  initial_state,      ///< the job's components of each problem's initial state
  section_points,     ///< the last K section points of the ring, oldest first
  attractor,          ///< the grouping of members into attractors (scan/attractors.hpp) ...
  attractor_count,    ///< ... its count per grid point
  basin_share,        ///< ... its members' shares per grid point
};

struct FieldSpec {
  Field field;
  const char* name;
  Element element;  ///< in the atlas
  Trailing trailing;
  unsigned requires;
  OutputSet outputs;  ///< what the batch must record for it
  Source source;
  Output output;        ///< read by Source::output*
  bool per_grid_point;  ///< one entry per grid point (the member dimension dropped)
  const char* units;    ///< in the model's own units: time, state (of each component), ...; "1" for counts, "" for codes
  const char* description;
  const char* codes;  ///< what its integer values mean (nullptr: plain numbers)
};

const std::vector<FieldSpec>& field_table();
const FieldSpec& field_spec(Field f);
const char* field_name(Field f);
/// What a batch must record for these fields, always_recorded included.
OutputSet field_outputs(const std::vector<Field>& fields);
/// The field of that name; nullptr when there is none.
const FieldSpec* find_field(const std::string& name);
/// The names of a field's trailing dimensions (and of their coordinate variables), in order.
std::vector<std::string> trailing_dimensions(Trailing t);
/// Whether `name` is a dimension that no scan axis makes (member, problem, component, ...).
bool is_non_axis_dimension(const std::string& name);
/// Why a scan axis may not have this name, or "" when it may: an atlas holds its fields, the
/// coordinate variables of its dimensions and the /progress group side by side at its root.
std::string reserved_atlas_name(const std::string& name);
/// Every field's name, comma-separated (for messages).
std::string field_names();
/// A field's entry in words (for `odeatlas fields` and docs/jobs.md).
struct FieldRow {
  std::string name, type, shape, needs, units, description;
};
std::vector<FieldRow> field_rows();
/// The table as Markdown, the fields table of docs/jobs.md.
std::string field_table_markdown();

}  // namespace odeatlas

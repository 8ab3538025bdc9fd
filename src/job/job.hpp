// A scan job as read from its TOML file: the model, what varies (axes, ensemble), how to
// integrate, what to record. Pure data; job_parser reads it, scan/ turns it into problems.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "kernels/settings.hpp"
#include "src/backends/backend.hpp"
#include "src/fields/field_table.hpp"
#include "src/refine/refine_settings.hpp"

namespace odeatlas {

/// What an axis name refers to: a model parameter or an initial-state component.
struct AxisTarget {
  enum Kind { parameter, state } kind = parameter;
  int index = 0;
  std::string name;
};

/// One scan axis; a zipped axis walks several targets together (values[t][i] for target t).
struct Axis {
  std::string label;  ///< the name, or the names joined by '+'
  std::vector<AxisTarget> targets;
  std::vector<std::vector<double>> values;
  /// How the values were given: refined levels place their points between them in the same
  /// spacing (a list: linearly between neighbours).
  enum class Spacing { list, linear, logarithmic } spacing = Spacing::list;
  long long size() const { return values.empty() ? 0 : static_cast<long long>(values[0].size()); }
};

/// Random initial states per grid point, from a counter-based generator keyed by
/// (seed, problem index, component): the same whatever the rank count or tiling.
struct Ensemble {
  bool present = false;
  long long count = 1;
  std::uint64_t seed = 0;
  struct Range {
    int component;
    double low, high;
  };
  std::vector<Range> ranges;
};

struct Job {
  std::string source;  ///< the job file's path (for messages)
  std::string title, description;  ///< the job's own words about itself (the atlas's title)
  std::string model;
  std::string model_source;  ///< a model compiled at run time: its text (empty for a built-in model)
  std::vector<double> parameters;     ///< every model parameter (defaults filled in)
  std::vector<double> initial_state;  ///< every component
  std::vector<Axis> axes;             ///< outermost first
  Ensemble ensemble;
  SolverOptions solver;
  Protocol protocol;
  /// The section period is each problem's global period, lcm of its forcing periods (the
  /// model's second_period), rather than protocol.section_period.
  bool global_section = false;
  std::vector<Field> fields;
  std::vector<int> components;  ///< components recorded by per-component fields
  /// The [refine] table: levels computed after this job's own grid (level 0). Not part of
  /// `text` and `hash`, which are level 0's: an atlas refined further stays the same job's.
  RefineSettings refine;
  long long tile_size = 4096;
  int section_points = 32;  ///< the last K recorded section points are kept
  int max_period = 6;       ///< periods searched for, 1..max_period
  double period_tolerance = 1e-6;
  double winding_hysteresis = 1e-6;  ///< how far y1 must fall from a maximum for it to count a turn
  /// `[bench] projects`: the full job this one is a sample of (path resolved against this job
  /// file's folder); `odeatlas bench` projects that job's time from this one's rate.
  std::string projects;
  std::string text;  ///< the effective job (file + overrides) in canonical TOML
  std::string hash;  ///< of `text`: an atlas belongs to exactly one job
};

}  // namespace odeatlas

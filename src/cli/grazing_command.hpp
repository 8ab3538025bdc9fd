// `odeatlas grazing ATLAS.h5 --out LINES.json`: the grazing lines of a y2E map (an atlas of
// the grazing protocol: stop at the (k+1)-th impact, record y2 there) as polylines, and the
// focal points they wind around, with coordinates and uncertainties.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "src/analysis/edge_sampling.hpp"
#include "src/analysis/focal_search.hpp"
#include "src/analysis/jump_lines.hpp"
#include "src/analysis/line_tracing.hpp"
#include "src/atlas/field_grid.hpp"

namespace CLI {
class App;
}

namespace odeatlas {

struct GrazingArguments {
  FieldQuery query{"", "event_state", {}, {}, "first", true};
  std::string out;                  ///< JSON
  std::string png;                  ///< optional: the map with lines and focal points drawn
  JumpCriteria jumps;
  EdgeSamplingSettings lines;       ///< depth 0: the lines from the map alone
  std::optional<long long> line_budget;  ///< problems for sampling and tracing; default: 8 a map cell, at least 2^21
  LineTracingSettings tracing;      ///< waves 0: open ends not followed
  FocalSearchSettings search;       ///< refine.levels 0: report the map's lowest minima unrefined
  std::string backend = "auto";
  std::optional<long long> order;   ///< k; default: the atlas job's stop_count - 1
};

CLI::App* add_grazing_command(CLI::App& app, GrazingArguments& args);

/// Writes the JSON (and the PNG); InputError for bad atlases, fields or options.
void extract_grazing_lines(GrazingArguments args);

}  // namespace odeatlas

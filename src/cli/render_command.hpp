// `odeatlas render ATLAS.h5 --field F [--select DIM=VALUE ...] --out F.png`: a field over two
// dimensions of an atlas, as a labelled PNG with a colour bar or legend (optionally with lines
// and points drawn over it); `odeatlas render TRACE.csv ... --out F.png`: a time series.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "src/analysis/jump_lines.hpp"
#include "src/atlas/field_grid.hpp"

namespace CLI {
class App;
}

namespace odeatlas {

struct RenderArguments {
  std::vector<std::string> inputs;  ///< one atlas, or one or more trace CSV files
  FieldQuery query;                 ///< atlas and field (query.atlas = inputs[0])
  std::string out;
  std::string palette = "auto";
  std::optional<double> low, high;  ///< colour range (default: the data's)
  bool level_boundaries = false;    ///< an adaptive scan's composite: draw where the finest level changes
  // Trace plots:
  std::string component = "y1";     ///< what to plot against t
  double grazing_velocity = 0.1;    ///< an impact slower than this counts as grazing
  std::string grazing_component = "y2";
  std::vector<std::string> labels;  ///< one per trace (default: the file names)
};

/// A point drawn over a field with error bars, in the grid's index coordinates.
struct Marker {
  double x = 0, y = 0, half_width_x = 0, half_width_y = 0;
};

/// Lines and points to draw over a field, in the grid's index coordinates.
struct Overlay {
  std::vector<Polyline> lines;
  std::vector<Marker> points;
};

CLI::App* add_render_command(CLI::App& app, RenderArguments& args);

/// Writes the PNG: a field of an atlas, or trace CSV time series (chosen by the input);
/// InputError for unknown fields, dimensions, values, palettes or malformed traces.
void render(const RenderArguments& args);

/// Draws a field grid (with the overlay) into a PNG.
void render_field(const FieldGrid& grid, const std::string& title, const RenderArguments& args, const Overlay& overlay = {});

}  // namespace odeatlas

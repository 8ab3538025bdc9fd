// Time series from `odeatlas trace` CSV files, one panel per file: a component against t with
// the events on the surface marked, transversal impacts and grazings apart (the founding
// paper's Fig. 3).
#pragma once

#include <string>
#include <vector>

namespace odeatlas {

struct TracePlotStyle {
  std::string component = "y1";         ///< plotted against t; its zero is the impact surface
  std::string velocity_component = "y2";
  double grazing_velocity = 0.1;        ///< an event on the surface slower than this is a grazing
  double surface_distance = 0.01;       ///< an event this close to the surface is on it
};

/// Reads the CSV files and writes one PNG; InputError naming the file and line of anything
/// malformed, or a component a file does not have.
void render_traces(const std::vector<std::string>& csv_files, const std::vector<std::string>& labels,
                   const TracePlotStyle& style, const std::string& png);

}  // namespace odeatlas

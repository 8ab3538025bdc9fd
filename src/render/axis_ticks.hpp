// The ticks of a map's axis: at round coordinates, wherever they lie along the axis.
#pragma once

#include <string>
#include <vector>

#include "src/atlas/field_grid.hpp"

namespace odeatlas {

struct AxisTick {
  double index;  ///< where, as a fractional index along the axis
  std::string text;
};

/// Ticks at round coordinates (ticks_within), each where its coordinate lies along the axis
/// (between entries where the coordinates are not evenly spaced, as on a logspace axis); an
/// axis of names, or without coordinates, is ticked at round indices.
std::vector<AxisTick> axis_ticks(const GridAxis& axis);

}  // namespace odeatlas

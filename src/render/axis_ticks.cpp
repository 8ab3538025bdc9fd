// The ticks of a map's axis (see axis_ticks.hpp).
#include "src/render/axis_ticks.hpp"

#include <algorithm>
#include <cmath>

#include "src/render/ticks.hpp"

namespace odeatlas {

std::vector<AxisTick> axis_ticks(const GridAxis& axis) {
  std::vector<AxisTick> out;
  if (!axis.labels.empty() || axis.values.size() < 2) {  // by index: the whole ones
    for (double v : ticks_within(0, static_cast<double>(axis.size) - 1).values)
      if (v == std::floor(v)) out.push_back({v, axis.text(static_cast<std::size_t>(v))});
    return out;
  }
  const Ticks t = ticks_within(std::min(axis.values.front(), axis.values.back()), std::max(axis.values.front(), axis.values.back()));
  for (double v : t.values) {
    const double index = axis.index_of(v);
    if (!std::isnan(index)) out.push_back({index, t.text(v)});
  }
  return out;
}

}  // namespace odeatlas

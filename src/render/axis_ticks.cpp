// The ticks of a map's axis (see axis_ticks.hpp).
#include "src/render/axis_ticks.hpp"

#include <algorithm>
#include <cmath>

#include "src/render/ticks.hpp"

namespace odeatlas {

std::vector<AxisTick> axis_ticks(const GridAxis& axis) {
  const bool by_index = !axis.labels.empty() || axis.values.size() < 2;
  const double low = by_index ? 0.0 : std::min(axis.values.front(), axis.values.back());
  const double high = by_index ? static_cast<double>(axis.size) - 1 : std::max(axis.values.front(), axis.values.back());
  // The least round step that makes at most `bins` intervals (matplotlib's MaxNLocator); twice
  // the bins when a coarse step leaves fewer than three ticks inside (0.5 .. 2: 1.0, 1.5 becomes
  // 0.6, 0.8, .., 1.8).
  std::vector<AxisTick> out;
  for (int bins : {5, 10}) {
    out.clear();
    const Ticks t = nice_ticks(low, high, bins + 1);
    for (double v : t.values) {
      if (by_index) {
        if (v >= 0 && v <= high && v == std::floor(v)) out.push_back({v, axis.text(static_cast<std::size_t>(v))});
        continue;
      }
      const double index = axis.index_of(v);
      if (!std::isnan(index)) out.push_back({index, t.text(v)});
    }
    if (out.size() >= 3 || (by_index && axis.size < 3)) break;
  }
  return out;
}

}  // namespace odeatlas

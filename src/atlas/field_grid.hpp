// A field of an atlas as a 2-D grid over two of its dimensions: the selection (--select),
// masking (--where) and reduction over ensemble members that `render` and `grazing` share.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace odeatlas {

/// One dimension of an atlas field: its name, coordinates (or labels) and unit.
struct GridAxis {
  std::string name;
  std::size_t size = 0;
  std::vector<double> values;       ///< coordinates, when the dimension has numeric ones
  std::vector<std::string> labels;  ///< names (components, zipped axes)
  std::string unit;
  bool initial_state = false;  ///< an axis of initial values: shown as "y2(0)"

  /// The coordinate (or label, or index) of entry i as text.
  std::string text(std::size_t i) const;
  /// "name [unit]" (just the name without a unit; "y2(0) [state]" for an initial value).
  std::string title() const;
  /// The coordinate at a fractional index (linear between entries; the index itself without
  /// numeric coordinates).
  double coordinate(double index) const;
  /// The fractional index at which the coordinates reach `value` (the inverse of coordinate()
  /// on monotonic coordinates); NaN outside them, or where they are not monotonic.
  double index_of(double value) const;
  /// Half the coordinate spacing around a fractional index: the resolution there.
  double half_spacing(double index) const;
};

/// What to read: the field, fixed indices of other dimensions, a mask, and how members reduce.
struct FieldQuery {
  std::string atlas, field;
  std::vector<std::string> selects;  ///< DIM=VALUE (nearest coordinate), DIM=#INDEX, or a label (component=y2)
  std::vector<std::string> wheres;   ///< FIELD=VALUE: keep only problems whose FIELD has VALUE
  std::string reduce = "max";        ///< over the free dimensions left (members): max, min, mean, first, spread (max - min)
  bool absolute = false;             ///< |value| (y2E is negative at an impact)
  /// An adaptive scan's finest level drawn (its composite over the refined axes): -1 every
  /// level the atlas has, 0 level 0 alone.
  int finest_level = -1;
};

/// The field over two dimensions, y (rows, the outer one) and x; NaN where nothing is left.
struct FieldGrid {
  GridAxis y, x;
  std::vector<double> values;  ///< row-major: values[iy * x.size + ix]
  std::string selection;       ///< "component = y2, period = 1": what was fixed or masked
  /// A composite of refined levels: per value, the finest level covering it (empty otherwise).
  std::vector<int> level;
  double at(std::size_t iy, std::size_t ix) const { return values[iy * x.size + ix]; }
};

/// Reads the grid; InputError for missing or foreign files, unknown fields, dimensions or
/// values, and for fields that do not leave two dimensions of size > 1.
FieldGrid read_field_grid(const FieldQuery& query);

}  // namespace odeatlas

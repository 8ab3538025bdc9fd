// Focal points of grazing lines, seen in a map. The founding paper's focal points (Sect. 7)
// are initial conditions whose orbit runs into a saddle (an impacting Shil'nikov-like orbit).
// Orbits started near one linger by the saddle, then spiral away from it and graze at ever
// more places the closer they start: the lines accumulate there. The slowest passage of an
// orbit (the least |f| along it, the min_speed field) tends to 0 as a power of the distance to
// the focal point, a cusp; so the candidates are the minima of min_speed. Pure grid geometry.
#pragma once

#include <cstddef>
#include <vector>

namespace odeatlas {

struct GridMinimum {
  double x = 0, y = 0;  ///< fractional column and row indices
  double value = 0;
};

/// The lowest local minima of `values` (cells with no lower neighbour among their 8; row-major,
/// nx columns, ny rows; NaN cells never count), at least `radius` cells apart, lowest first, at
/// most `count`. A flat minimum is placed at the middle of its connected equal cells (up to two
/// cells away).
std::vector<GridMinimum> find_minima(const std::vector<double>& values, std::size_t nx, std::size_t ny, double radius,
                                     std::size_t count);

}  // namespace odeatlas

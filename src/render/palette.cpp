// Colour maps for atlas fields.
#include "src/render/palette.hpp"

#include <cmath>

#include "src/util/errors.hpp"

namespace odeatlas {

Palette palette_named(const std::string& name) {
  if (name == "period") return Palette::periods;
  if (name == "whitered") return Palette::white_red;
  if (name == "viridis") return Palette::viridis;
  throw InputError("unknown palette '" + name + "' (period, whitered, viridis)");
}

Rgb period_colour(double v) {
  if (std::isnan(v)) return {210, 210, 210};
  static const Rgb colours[7] = {{0, 0, 0},       {31, 119, 180}, {255, 127, 14}, {44, 160, 44},
                                 {214, 39, 40},   {148, 103, 189}, {23, 190, 207}};
  const int p = static_cast<int>(std::lround(v));
  return (p >= 1 && p <= 6) ? colours[p] : colours[0];
}

Rgb white_red(double v, double lo, double hi) {
  if (std::isnan(v)) return {210, 210, 210};
  double u = hi > lo ? (v - lo) / (hi - lo) : 0;
  u = u < 0 ? 0 : u > 1 ? 1 : u;
  const auto g = static_cast<std::uint8_t>(255 * (1 - u));
  return {255, g, g};
}

Rgb viridis(double v, double lo, double hi) {
  if (std::isnan(v)) return {210, 210, 210};
  static const double stops[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  double u = hi > lo ? (v - lo) / (hi - lo) : 0.5;
  u = u < 0 ? 0 : u > 1 ? 1 : u;
  const double x = u * 4;
  const int i = x >= 4 ? 3 : static_cast<int>(x);
  const double f = x - i;
  auto mix = [&](int c) { return static_cast<std::uint8_t>(stops[i][c] + (stops[i + 1][c] - stops[i][c]) * f); };
  return {mix(0), mix(1), mix(2)};
}

}  // namespace odeatlas

// Colour maps for atlas fields: periods (the paper's Fig. 1), white-to-red (Fig. 4), viridis.
#pragma once

#include <string>

#include "src/render/image.hpp"

namespace odeatlas {

enum class Palette { periods, white_red, viridis };

/// From a name ("period", "whitered", "viridis"); InputError otherwise.
Palette palette_named(const std::string& name);

/// Periods: 1..6 each its colour, 0 (none: chaos or longer) black; NaN: light grey.
Rgb period_colour(double value);
/// White at lo, red at hi and above (the paper's Fig. 4 for y2E with lo = 0, hi = 1.5).
Rgb white_red(double value, double lo, double hi);
/// Perceptually uniform dark blue -> green -> yellow.
Rgb viridis(double value, double lo, double hi);

}  // namespace odeatlas

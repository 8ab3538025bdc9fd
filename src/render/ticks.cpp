// Round-number axis ticks (see ticks.hpp).
#include "src/render/ticks.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace odeatlas {

Ticks nice_ticks(double low, double high, int count) {
  if (!(high > low)) {
    low -= 0.5;
    high += 0.5;
  }
  const double raw = (high - low) / std::max(1, count - 1);
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power * 10;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * power >= raw) {
      step = m * power;
      break;
    }
  Ticks t{std::floor(low / step) * step, std::ceil(high / step) * step, {}, step};
  for (double v = t.low; v <= t.high + 0.5 * step; v += step) t.values.push_back(std::fabs(v) < 1e-12 * step ? 0.0 : v);
  return t;
}

Ticks ticks_within(double low, double high) {
  Ticks t{};
  for (int bins : {5, 10}) {
    t = nice_ticks(low, high, bins + 1);
    const double slack = 1e-9 * t.step;
    t.values.erase(std::remove_if(t.values.begin(), t.values.end(), [&](double v) { return v < low - slack || v > high + slack; }),
                   t.values.end());
    if (t.values.size() >= 3) break;
  }
  return t;
}

std::string Ticks::text(double v) const {
  const int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  return fmt::format("{:.{}f}", v, decimals);
}

}  // namespace odeatlas

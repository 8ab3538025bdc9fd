// The search for every focal point of a map (see focal_search.hpp).
#include "src/analysis/focal_search.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "src/analysis/focal_points.hpp"

namespace odeatlas {
namespace {

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

long long problems_of(const RefinementSettings& s) { return static_cast<long long>(s.levels) * s.cells * s.cells; }

}  // namespace

FocalSearch search_focal_points(const FieldGrid& speeds, const Job& job, std::size_t x_axis, std::size_t y_axis,
                                const FocalSearchSettings& s, Backend& backend) {
  FocalSearch out;
  out.threshold = s.threshold * median(speeds.values);
  const std::size_t nx = speeds.x.size, ny = speeds.y.size;
  std::vector<GridMinimum> minima = find_minima(speeds.values, nx, ny, s.radius, s.candidates);
  minima.erase(std::remove_if(minima.begin(), minima.end(), [&](const GridMinimum& m) { return !(m.value < out.threshold); }),
               minima.end());
  spdlog::debug("focal points: {} candidates (local minima of min_speed below {:.3g}, {} x the map's median)", minima.size(),
                out.threshold, s.threshold);
  // The same focal point: within a map cell along both axes.
  const auto same = [&](const GridMinimum& m, const RefinedFocalPoint& a, const FocalCandidate& b) {
    return std::fabs(a.x - b.refined.x) < 2 * speeds.x.half_spacing(m.x) && std::fabs(a.y - b.refined.y) < 2 * speeds.y.half_spacing(m.y);
  };
  for (const GridMinimum& m : minima) {
    FocalCandidate c;
    c.x = speeds.x.coordinate(m.x);
    c.y = speeds.y.coordinate(m.y);
    c.map_min_speed = m.value;
    // Windows start at 4 x 4 map cells around the candidate, so that a tip between cells is inside.
    const double half_x = 4 * speeds.x.half_spacing(m.x), half_y = 4 * speeds.y.half_spacing(m.y);
    c.screened = refine_focal_point(job, x_axis, y_axis, c.x, c.y, half_x, half_y, s.screen, backend);
    out.problems += problems_of(s.screen);
    const auto known = std::find_if(out.focal_points.begin(), out.focal_points.end(),
                                    [&](const FocalCandidate& f) { return same(m, c.screened, f); });
    if (!c.screened.converges) {
      c.verdict = fmt::format("its least min_speed levels off in the screening windows ({:.3g} -> {:.3g})", c.screened.min_speeds.front(),
                              c.screened.min_speeds.back());
    } else if (known != out.focal_points.end()) {
      c.verdict = fmt::format("screened onto the focal point at ({:.6f}, {:.6f})", known->refined.x, known->refined.y);
    } else {
      c.refined = refine_focal_point(job, x_axis, y_axis, c.x, c.y, half_x, half_y, s.refine, backend);
      out.problems += problems_of(s.refine);
      const auto twin = std::find_if(out.focal_points.begin(), out.focal_points.end(),
                                     [&](const FocalCandidate& f) { return same(m, c.refined, f); });
      if (!c.refined.converges)
        c.verdict = fmt::format("its least min_speed levels off when refined ({:.3g} -> {:.3g})", c.refined.min_speeds.front(),
                                c.refined.min_speeds.back());
      else if (twin != out.focal_points.end())
        c.verdict = fmt::format("refined onto the focal point at ({:.6f}, {:.6f})", twin->refined.x, twin->refined.y);
      else
        c.verdict = "focal point";
    }
    spdlog::debug("candidate ({:.6f}, {:.6f}), map min_speed {:.3g}: {}", c.x, c.y, c.map_min_speed, c.verdict);
    (c.verdict == "focal point" ? out.focal_points : out.rejected).push_back(std::move(c));
  }
  std::sort(out.focal_points.begin(), out.focal_points.end(),
            [](const FocalCandidate& a, const FocalCandidate& b) { return a.refined.min_speeds.back() < b.refined.min_speeds.back(); });
  return out;
}

}  // namespace odeatlas

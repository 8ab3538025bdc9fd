// Focal-point refinement by nested windows (see focal_refinement.hpp).
#include "src/analysis/focal_refinement.hpp"

#include <spdlog/spdlog.h>

#include <cmath>

#include "src/analysis/focal_points.hpp"
#include "src/scan/batch_request.hpp"
#include "src/scan/scan_space.hpp"
#include "src/util/errors.hpp"

namespace odeatlas {

namespace {

std::vector<double> linspace(double low, double high, int n) {
  std::vector<double> v(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) v[static_cast<std::size_t>(i)] = low + (high - low) * i / (n - 1);
  return v;
}

}  // namespace

bool refinable(const Job& job) {
  return job.axes.size() == 2 && !job.ensemble.present && job.axes[0].targets.size() == 1 && job.axes[1].targets.size() == 1;
}

RefinedFocalPoint refine_focal_point(const Job& job, std::size_t x_axis, std::size_t y_axis, double x, double y, double half_x,
                                     double half_y, const RefinementSettings& s, Backend& backend) {
  if (!refinable(job) || x_axis > 1 || y_axis > 1 || x_axis == y_axis)
    throw InputError(job.source + ": refining focal points needs a job with exactly two single axes and no ensemble");
  if (s.levels < 1 || s.cells < 8 || !(s.zoom > 1)) throw InputError("refinement: levels >= 1, cells >= 8 and zoom > 1 needed");
  Job window = job;
  window.tile_size = static_cast<long long>(s.cells) * s.cells;
  RefinedFocalPoint out{x, y, half_x, half_y, {}, {}, {}, false};
  const std::size_t n = static_cast<std::size_t>(s.cells);
  double step_x = 0, step_y = 0;  // the window's cell
  for (int level = 0; level < s.levels; ++level) {
    window.axes[x_axis].values = {linspace(out.x - half_x, out.x + half_x, s.cells)};
    window.axes[y_axis].values = {linspace(out.y - half_y, out.y + half_y, s.cells)};
    const ScanSpace space(window);
    std::vector<long long> problems(static_cast<std::size_t>(space.problem_count()));
    for (std::size_t i = 0; i < problems.size(); ++i) problems[i] = static_cast<long long>(i);
    BatchRequest rq = batch_request(window);
    rq.outputs.add(Output::min_speed);
    space.fill(problems, rq);
    BatchResult r;
    backend.run(rq, r);
    // Row-major over (outer axis, inner axis): rows are y when y is the outer axis.
    std::vector<double> speeds(n * n);
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t i = 0; i < n; ++i) speeds[j * n + i] = r.get<Output::min_speed>()[y_axis < x_axis ? j * n + i : i * n + j];
    const std::vector<GridMinimum> m = find_minima(speeds, n, n, static_cast<double>(n), 1);
    if (m.empty()) throw InputError("refinement: no problem of a window has a min_speed");
    step_x = 2 * half_x / (s.cells - 1);
    step_y = 2 * half_y / (s.cells - 1);
    const double nx = out.x - half_x + m[0].x * step_x, ny = out.y - half_y + m[0].y * step_y;
    spdlog::debug("refinement level {}: window {:.3g} x {:.3g}, least min_speed {:.3g} at ({:.10f}, {:.10f})", level, 2 * half_x,
                  2 * half_y, m[0].value, nx, ny);
    out.x = nx;
    out.y = ny;
    out.min_speeds.push_back(m[0].value);
    out.xs.push_back(nx);
    out.ys.push_back(ny);
    half_x /= s.zoom;
    half_y /= s.zoom;
  }
  // The uncertainty: the larger of the last two shifts of the estimate (from the candidate, for
  // the first window), plus one cell of the last window. (The last shift alone understates it
  // where the tip's min_speed has stopped falling as a cusp's would, the integration's accuracy
  // flooring it: there the estimates jitter.)
  const std::size_t L = out.min_speeds.size(), mid = L / 2;
  double moved_x = 0, moved_y = 0;
  for (std::size_t l = L >= 2 ? L - 2 : 0; l < L; ++l) {
    moved_x = std::fmax(moved_x, std::fabs(out.xs[l] - (l > 0 ? out.xs[l - 1] : x)));
    moved_y = std::fmax(moved_y, std::fabs(out.ys[l] - (l > 0 ? out.ys[l - 1] : y)));
  }
  out.uncertainty_x = moved_x + step_x;
  out.uncertainty_y = moved_y + step_y;
  // A tip: over the finer half of the levels the least speed keeps falling with the window,
  // by at least zoom^0.25 per level. (Not like the window itself: an orbit passing a saddle at
  // offset d comes within d^(mu / (mu + lambda)) of it, with mu, lambda its stable and unstable
  // rates -- d^0.75 for the relief valve; an ordinary minimum levels off at its value.)
  if (L >= 3) {
    const double per_level = std::pow(out.min_speeds[mid] / out.min_speeds[L - 1], 1.0 / static_cast<double>(L - 1 - mid));
    out.converges = per_level >= std::pow(s.zoom, 0.25);
  }
  return out;
}

}  // namespace odeatlas

// Sampling a job's problems at points of its axes (see job_points.hpp).
#include "src/analysis/job_points.hpp"

#include <algorithm>

#include "src/analysis/focal_refinement.hpp"
#include "src/scan/batch_request.hpp"
#include "src/scan/scan_space.hpp"
#include "src/util/errors.hpp"

namespace odeatlas {

PointSampler event_state_sampler(const Job& job, std::size_t x_axis, std::size_t y_axis, int component, Backend& backend) {
  if (!refinable(job) || x_axis > 1 || y_axis > 1 || x_axis == y_axis)
    throw InputError(job.source + ": sampling problems between the grid's cells needs a job with exactly two single axes and no ensemble");
  if (component < 0) throw InputError("sampling: no state component");
  return [&job, x_axis, y_axis, component, &backend](const std::vector<double>& xs, const std::vector<double>& ys) {
    constexpr std::size_t batch = 1 << 16;  // problems integrated at once (bounds the memory)
    std::vector<double> out;
    out.reserve(xs.size());
    for (std::size_t first = 0; first < xs.size(); first += batch) {
      const std::size_t n = std::min(batch, xs.size() - first);
      // The points as one zipped axis of both targets.
      Job points = job;
      Axis axis;
      axis.label = job.axes[x_axis].label + "+" + job.axes[y_axis].label;
      axis.targets = {job.axes[x_axis].targets[0], job.axes[y_axis].targets[0]};
      axis.values = {std::vector<double>(xs.begin() + static_cast<long>(first), xs.begin() + static_cast<long>(first + n)),
                     std::vector<double>(ys.begin() + static_cast<long>(first), ys.begin() + static_cast<long>(first + n))};
      points.axes = {axis};
      points.tile_size = static_cast<long long>(n);
      const ScanSpace space(points);
      std::vector<long long> problems(n);
      for (std::size_t i = 0; i < n; ++i) problems[i] = static_cast<long long>(i);
      BatchRequest rq = batch_request(points);
      rq.outputs.add(Output::event_state);
      space.fill(problems, rq);
      BatchResult r;
      backend.run(rq, r);
      const std::vector<double>& state = r.get<Output::event_state>();
      for (std::size_t i = 0; i < n; ++i) out.push_back(state[static_cast<std::size_t>(component) * n + i]);
    }
    return out;
  };
}

}  // namespace odeatlas

// Lines between a map's cells: bisection along the edges where it jumps, and tracing past the
// ends of its lines, on synthetic y2E-like functions sampled exactly (no integration).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "src/analysis/edge_sampling.hpp"
#include "src/analysis/line_tracing.hpp"

namespace odeatlas {
namespace {

constexpr std::size_t n = 48;

using Function = std::function<double(double, double)>;

/// The map of f at the integer points 0..n-1 (coordinates = indices), and a sampler of f that
/// counts what it integrates.
struct Synthetic {
  FieldGrid grid;
  long long sampled = 0;
  Function f;
  explicit Synthetic(Function fn) : f(std::move(fn)) {
    for (GridAxis* a : {&grid.x, &grid.y}) {
      a->size = n;
      for (std::size_t i = 0; i < n; ++i) a->values.push_back(static_cast<double>(i));
    }
    grid.x.name = "x";
    grid.y.name = "y";
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t i = 0; i < n; ++i) grid.values.push_back(f(static_cast<double>(i), static_cast<double>(j)));
  }
  PointSampler sampler() {
    return [this](const std::vector<double>& xs, const std::vector<double>& ys) {
      std::vector<double> v;
      for (std::size_t i = 0; i < xs.size(); ++i) v.push_back(f(xs[i], ys[i]));
      sampled += static_cast<long long>(xs.size());
      return v;
    };
  }
};

/// A strip x0 < x < x0 + width (its grazing side: |y2E| like the square root of the distance to
/// its right edge, the line) between 1.2 on the left and 1.8 on the right: narrower than a cell,
/// so no pair of cells straddles it.
double thin_strip(double x, double x0, double width) {
  if (x <= x0) return 1.2;
  if (x < x0 + width) return 0.3 * std::sqrt(x0 + width - x);
  return 1.8;
}

TEST(EdgeSampling, FindsAndPlacesALineThatPassesBetweenTheCells) {
  const double x0 = 20.3, width = 0.35;  // the line at x = 20.65, between cells 20 and 21
  Synthetic s([&](double x, double) { return thin_strip(x, x0, width); });
  EXPECT_TRUE(extract_jump_lines(s.grid.values, n, n, JumpCriteria{}).empty());  // the map alone misses it
  const EdgeSamplingSettings settings;  // depth 6
  const SampledCrossings found = sample_crossings(s.grid, JumpCriteria{}, settings, s.sampler());
  EXPECT_EQ(found.edges, n);            // one jump edge a row
  EXPECT_EQ(found.crossings.size(), n);
  EXPECT_EQ(found.hidden, n);
  EXPECT_EQ(found.problems, s.sampled);
  EXPECT_LE(found.problems, static_cast<long long>(n) * 2 * settings.depth);  // a discontinuity or two an edge, a sample a level
  const auto lines = link_crossings(found.crossings, n, n, 3);
  ASSERT_EQ(lines.size(), 1u);
  ASSERT_EQ(lines[0].size(), n);
  // The midpoint of the last interval (2^-6 of a cell) that straddles it.
  for (const GridPoint& p : lines[0]) EXPECT_LE(std::fabs(p.x - (x0 + width)), 1.0 / 128 + 1e-12);
}

TEST(EdgeSampling, DismissesAStraddleThatIsASteepRiseAndStopsAtTheBudget) {
  // |y2E| rising steeply but continuously from 0.1 to 0.9 within cell 20..21: the map's pair
  // (0.1, 0.9) looks like a line, the samples show a ramp.
  Synthetic ramp([](double x, double) { return x <= 20 ? 0.1 : x >= 21 ? 0.9 : 0.1 + 0.8 * (x - 20); });
  EXPECT_EQ(map_crossings(ramp.grid.values, n, n, JumpCriteria{}).size(), n);
  const SampledCrossings found = sample_crossings(ramp.grid, JumpCriteria{}, EdgeSamplingSettings{}, ramp.sampler());
  EXPECT_TRUE(found.crossings.empty());
  EXPECT_EQ(found.dismissed, n);
  // A budget below the first level's needs: nothing integrated, the map's own straddles kept.
  Synthetic strip([](double x, double) { return thin_strip(x, 20.3, 0.35); });
  const SampledCrossings stopped = sample_crossings(strip.grid, JumpCriteria{}, EdgeSamplingSettings{6, 23}, strip.sampler());
  EXPECT_EQ(stopped.depth, 0);
  EXPECT_EQ(strip.sampled, 0);
}

/// The valve's tongue along y20 = 0 (docs/validation.md): a grazing region 0 < x < w(y) against
/// the map's left border, w = 1.6 (1 - y / 30) cells, wider than a cell at the bottom, ending at
/// y = 30 and thinner than a cell from y = 11 on: the strip of thin_strip.
double tongue(double x, double y) { return thin_strip(x, 0.0, 1.6 * (1 - y / 30)); }

TEST(LineTracing, FollowsATongueToItsTipAtTheFinestLattice) {
  Synthetic s(tongue);
  const std::vector<EdgeCrossing> map = map_crossings(s.grid.values, n, n, JumpCriteria{});
  double map_top = 0;
  for (const EdgeCrossing& c : map) map_top = std::fmax(map_top, crossing_point(c).y);
  ASSERT_LT(map_top, 23);  // the map loses it well before its tip (where it is 0.3 cells wide)
  const LineTracingSettings settings;  // 8-lattices, 3 levels: to 1/512 of a cell
  const TracedLines traced = trace_line_ends(s.grid, map, JumpCriteria{}, settings, 1000000, s.sampler());
  EXPECT_FALSE(traced.budget_spent);
  EXPECT_EQ(traced.problems, s.sampled);
  ASSERT_FALSE(traced.lines.empty());
  double top = 0;
  for (const Polyline& l : traced.lines)
    for (const GridPoint& p : l) {
      top = std::fmax(top, p.y);
      // On one of the tongue's edges, to within a lattice spacing of the coarsest level.
      const double right = std::fmax(0.0, 1.6 * (1 - p.y / 30));
      EXPECT_LT(std::fmin(std::fabs(p.x), std::fabs(p.x - right)), 1.0 / 8 + 1e-9) << p.x << ", " << p.y;
    }
  // The tip, where the tongue is 1/512 of a cell wide, is 30 * (1 - 1 / (512 * 1.6)) = 29.96.
  EXPECT_GT(top, 29.5);
  EXPECT_LE(top, 30.0);
}

TEST(LineTracing, KeepsToTheBudgetAndToComputedCells) {
  Synthetic s(tongue);
  const std::vector<EdgeCrossing> map = map_crossings(s.grid.values, n, n, JumpCriteria{});
  const TracedLines poor = trace_line_ends(s.grid, map, JumpCriteria{}, LineTracingSettings{}, 500, s.sampler());
  EXPECT_TRUE(poor.budget_spent);
  EXPECT_LE(poor.problems, 500);
  // Rows from 18 up not computed (NaN): nothing traced there.
  Synthetic partial(tongue);
  for (std::size_t j = 18; j < n; ++j)
    for (std::size_t i = 0; i < n; ++i) partial.grid.values[j * n + i] = NAN;
  const TracedLines cut = trace_line_ends(partial.grid, map_crossings(partial.grid.values, n, n, JumpCriteria{}), JumpCriteria{},
                                          LineTracingSettings{}, 1000000, partial.sampler());
  for (const Polyline& l : cut.lines)
    for (const GridPoint& p : l) EXPECT_LE(p.y, 17.0);
}

}  // namespace
}  // namespace odeatlas

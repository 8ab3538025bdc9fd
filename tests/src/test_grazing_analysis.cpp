// Grazing-line extraction and focal-point candidates on synthetic grids with known geometry.
#include <gtest/gtest.h>

#include <cmath>

#include "src/analysis/focal_points.hpp"
#include "src/analysis/jump_lines.hpp"

namespace odeatlas {
namespace {

constexpr std::size_t n = 64;

/// A y2E-like map: 0 on the line, growing like the square root of the distance on the grazing
/// side, and a jump to `far` on the other side of `side(x, y) = 0`.
template <class Side>
std::vector<double> grazing_map(Side side, double far) {
  std::vector<double> v(n * n);
  for (std::size_t j = 0; j < n; ++j)
    for (std::size_t i = 0; i < n; ++i) {
      const double s = side(static_cast<double>(i), static_cast<double>(j));
      v[j * n + i] = s < 0 ? 0.3 * std::sqrt(-s) : far;
    }
  return v;
}

TEST(JumpLines, AStraightGrazingLineIsOnePolylineWithinHalfACell) {
  const double x0 = 20.3;
  const auto lines = extract_jump_lines(grazing_map([&](double x, double) { return x - x0; }, 1.0), n, n, JumpCriteria{});
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].size(), n);
  for (const GridPoint& p : lines[0]) EXPECT_LE(std::fabs(p.x - x0), 0.5 + 1e-12);
}

TEST(JumpLines, ACircleIsOneClosedPolylineOnIt) {
  const double cx = 31.7, cy = 30.2, r = 17.4;
  const auto side = [&](double x, double y) { return std::hypot(x - cx, y - cy) - r; };
  const auto lines = extract_jump_lines(grazing_map(side, 1.2), n, n, JumpCriteria{});
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].front().x, lines[0].back().x);
  EXPECT_EQ(lines[0].front().y, lines[0].back().y);
  EXPECT_GT(lines[0].size(), 90u);
  for (const GridPoint& p : lines[0]) EXPECT_LE(std::fabs(std::hypot(p.x - cx, p.y - cy) - r), 0.75);
}

TEST(JumpLines, JumpsWithBothSidesFarFromZeroAreNotGrazingLines) {
  // The paper's "pale" lines: a lower-order grazing seen in a higher-order map, 0.6 to 1.2.
  std::vector<double> v(n * n);
  for (std::size_t j = 0; j < n; ++j)
    for (std::size_t i = 0; i < n; ++i) v[j * n + i] = i < 30 ? 0.6 : 1.2;
  EXPECT_TRUE(extract_jump_lines(v, n, n, JumpCriteria{}).empty());
  // Smooth maps have none either, even through zero.
  for (std::size_t j = 0; j < n; ++j)
    for (std::size_t i = 0; i < n; ++i) v[j * n + i] = std::fabs(0.02 * (static_cast<double>(i) - 30.5));
  EXPECT_TRUE(extract_jump_lines(v, n, n, JumpCriteria{}).empty());
}

TEST(JumpLines, NanCellsAndSpecksAreLeftOut) {
  auto v = grazing_map([](double x, double) { return x - 20.3; }, 1.0);
  for (std::size_t j = 0; j < n; ++j) v[j * n + 21] = NAN;  // the far side unknown all along
  EXPECT_TRUE(extract_jump_lines(v, n, n, JumpCriteria{}).empty());
  std::vector<double> speck(n * n, 1.0);
  speck[10 * n + 10] = 0.0;  // one cell: a loop of 4 points (5 with its closure), below min_points = 6
  EXPECT_TRUE(extract_jump_lines(speck, n, n, JumpCriteria{0.35, 0.25, 0.4, 6}).empty());
}

TEST(FocalPoints, ConeTipsComeBeforeAPositiveMinimumAndLieOnTheirCells) {
  std::vector<double> v(n * n);
  for (std::size_t j = 0; j < n; ++j)
    for (std::size_t i = 0; i < n; ++i) {
      const double x = static_cast<double>(i), y = static_cast<double>(j);
      const double cone1 = 0.01 * std::hypot(x - 12.2, y - 40.6), cone2 = 0.02 * std::hypot(x - 50.0, y - 9.0);
      const double bowl = 0.05 + 0.001 * ((x - 40) * (x - 40) + (y - 45) * (y - 45));
      v[j * n + i] = std::fmin(std::fmin(cone1, cone2), bowl);
    }
  const auto m = find_minima(v, n, n, 8, 5);
  ASSERT_GE(m.size(), 3u);
  EXPECT_NEAR(m[0].x, 50.0, 1e-12);
  EXPECT_NEAR(m[0].y, 9.0, 1e-12);
  EXPECT_NEAR(m[1].x, 12.0, 1e-12);
  EXPECT_NEAR(m[1].y, 41.0, 1e-12);
  EXPECT_NEAR(m[2].x, 40.0, 1e-12);
  EXPECT_NEAR(m[2].y, 45.0, 1e-12);
  EXPECT_NEAR(m[2].value, 0.05, 1e-12);
}

}  // namespace
}  // namespace odeatlas

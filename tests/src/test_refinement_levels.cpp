// An adaptive scan's levels (src/refine/refinement_levels.hpp): which points each level
// computes, that none is computed twice, and that the marks alone decide them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "src/refine/refinement_levels.hpp"
#include "src/refine/refinement_marks.hpp"

namespace odeatlas::refine {
namespace {

TEST(RefinementLevels, OneMarkedCellGetsItsBlockAndSharesItsCorners) {
  Levels l(3, 3, 2);
  EXPECT_EQ(l.point_count(0), 9);
  EXPECT_EQ(l.cells(0).size(), 4u);
  l.refine({{1, 0}});
  EXPECT_EQ(l.count(), 2);
  EXPECT_EQ(l.size_a(1), 5);
  // The 3 x 3 points of the cell's block at level 1 less its 4 corners, computed at level 0.
  EXPECT_EQ(l.point_count(1), 5);
  const std::vector<LatticeIndex> cells = l.cells(1);
  ASSERT_EQ(cells.size(), 4u);
  EXPECT_EQ(cells.front(), (LatticeIndex{2, 0}));
  EXPECT_EQ(cells.back(), (LatticeIndex{3, 1}));
  // Every corner of every level-1 cell is a computed point; the cell's corners are level 0's.
  for (const LatticeIndex& c : cells)
    for (const LatticeIndex& p : {c, LatticeIndex{c.i + 1, c.j}, LatticeIndex{c.i, c.j + 1}, LatticeIndex{c.i + 1, c.j + 1}})
      ASSERT_TRUE(l.find(1, p)) << p.i << "," << p.j;
  EXPECT_EQ(l.find(1, {2, 0})->level, 0);
  EXPECT_EQ(l.find(1, {2, 0})->index, 3);  // (1, 0) of level 0, row-major
  EXPECT_EQ(l.find(1, {3, 1})->level, 1);
  EXPECT_FALSE(l.find(1, {1, 1}));  // inside an unmarked cell
  EXPECT_FALSE(l.find(1, {5, 0}));  // outside the lattice
}

TEST(RefinementLevels, NeighboursShareTheirEdgesMidpoints) {
  Levels l(3, 2, 2);
  EXPECT_EQ(l.new_point_count({{0, 0}, {1, 0}}), 9);  // 5 + 5, the shared midpoint once
  l.refine({{1, 0}, {0, 0}, {1, 0}});                 // any order, repeats allowed
  EXPECT_EQ(l.point_count(1), 9);
  EXPECT_EQ(l.marked(0).size(), 2u);
}

TEST(RefinementLevels, TheMarksAloneDecideThePoints) {
  Levels a(6, 5, 2), b(6, 5, 2);
  a.refine({{0, 0}, {3, 2}, {4, 3}});
  b.refine({{4, 3}, {0, 0}, {3, 2}});
  ASSERT_EQ(a.point_count(1), b.point_count(1));
  for (long long k = 0; k < a.point_count(1); ++k) EXPECT_EQ(a.point(1, k), b.point(1, k));
  EXPECT_NO_THROW(a.refine({{0, 0}}));  // (0, 0) is a cell of level 1: in the block of (0, 0)
}

TEST(RefinementLevels, MarkingEverythingComputesTheFineGridOnceEach) {
  // Every cell marked at every level: the points of all levels are the finest lattice, each once.
  for (const int factor : {2, 3}) {
    Levels l(5, 4, factor);
    for (int level = 0; level < 2; ++level) l.refine(l.cells(level));
    std::set<std::pair<long long, long long>> seen;
    long long total = 0;
    for (int level = 0; level < l.count(); ++level)
      for (long long k = 0; k < l.point_count(level); ++k) {
        LatticeIndex p = l.point(level, k);
        for (int up = level; up < 2; ++up) p = {p.i * factor, p.j * factor};
        EXPECT_TRUE(seen.insert({p.i, p.j}).second) << "computed twice";
        ++total;
      }
    EXPECT_EQ(total, l.size_a(2) * l.size_b(2));
    for (long long i = 0; i < l.size_a(2); ++i)
      for (long long j = 0; j < l.size_b(2); ++j) {
        const auto at = l.find(2, {i, j});
        ASSERT_TRUE(at);
        EXPECT_EQ(l.find(at->level, l.point(at->level, at->index)).value().index, at->index);
      }
  }
}

TEST(RefinementLevels, OnlyCellsOfTheLastLevelCanBeMarked) {
  Levels l(3, 3, 2);
  l.refine({{0, 0}});
  EXPECT_THROW(l.refine({{3, 3}}), std::invalid_argument);  // level 1 has cells only in the block of (0, 0)
  EXPECT_NO_THROW(l.refine({{1, 1}}));
  EXPECT_EQ(l.count(), 3);
  EXPECT_THROW(Levels(1, 5, 2), std::invalid_argument);
  EXPECT_THROW(Levels(5, 5, 1), std::invalid_argument);
}

TEST(RefinementLevels, MarkRules) {
  const MarkRule same{MarkRule::Kind::categorical, 0};
  EXPECT_FALSE(marks(same, {1, 1, 1, 1}));
  EXPECT_TRUE(marks(same, {1, 1, 2, 1}));
  EXPECT_TRUE(marks(same, {1, 1, NAN, 1}));
  EXPECT_FALSE(marks(same, {NAN, NAN, NAN, NAN}));
  const MarkRule absolute{MarkRule::Kind::absolute, 0.5};
  EXPECT_FALSE(marks(absolute, {1.0, 1.2, 1.4, 1.5}));
  EXPECT_TRUE(marks(absolute, {1.0, 1.2, 1.4, 1.6}));
  const MarkRule relative{MarkRule::Kind::relative, 0.1};
  EXPECT_FALSE(marks(relative, {10.0, 10.5, 10.9, 10.2}));
  EXPECT_TRUE(marks(relative, {10.0, 10.5, 11.2, 10.2}));
}

}  // namespace
}  // namespace odeatlas::refine

namespace odeatlas::refine {
namespace {

/// A map with a curved boundary: 1 inside the circle of radius 0.3 about (0.5, 0.45), else 0.
double disc(double x, double y) { return (x - 0.5) * (x - 0.5) + (y - 0.45) * (y - 0.45) < 0.09 ? 1.0 : 0.0; }

TEST(RefinementMarks, ThreeLevelsFollowTheBoundaryAndMatchTheFineGrid) {
  // A 17 x 17 level 0 over [0, 1]^2 with three levels of factor 2: effectively 129 x 129.
  Levels l(17, 17, 2);
  std::vector<std::vector<double>> values(4);
  auto coordinate = [&](int level, long long i) { return double(i) / double(l.size_a(level) - 1); };
  auto compute = [&](int level) {
    for (long long k = 0; k < l.point_count(level); ++k) {
      const LatticeIndex p = l.point(level, k);
      values[std::size_t(level)].push_back(disc(coordinate(level, p.i), coordinate(level, p.j)));
    }
  };
  const FieldValue value = [&](std::size_t, const PointAt& at, long long) { return values[std::size_t(at.level)][std::size_t(at.index)]; };
  compute(0);
  for (int level = 0; level < 3; ++level) {
    l.refine(marked_cells(l, level, {{MarkRule::Kind::categorical, 0}}, 1, value));
    compute(level + 1);
  }
  long long problems = 0;
  for (int level = 0; level < 4; ++level) problems += l.point_count(level);
  EXPECT_LT(problems, 129 * 129 / 5);  // the boundary's few percent of the plane
  // The composite at the finest lattice: each point from the finest level that covers it (the
  // corners of its level-3 cell where one exists, else of the coarsest cell around it). It
  // disagrees with the map only in cells the boundary crosses at level 3, next to it.
  int wrong = 0;
  for (long long i = 0; i < 129; ++i)
    for (long long j = 0; j < 129; ++j) {
      const double truth = disc(coordinate(3, i), coordinate(3, j));
      double composite = NAN;
      for (int level = 3; level >= 0 && std::isnan(composite); --level) {
        const long long scale = 1LL << (3 - level);
        const LatticeIndex corner{std::min(i / scale, l.size_a(level) - 1), std::min(j / scale, l.size_b(level) - 1)};
        if (const auto at = l.find(level, corner)) composite = values[std::size_t(at->level)][std::size_t(at->index)];
      }
      if (composite != truth) {
        ++wrong;
        const double r = std::hypot(coordinate(3, i) - 0.5, coordinate(3, j) - 0.45);
        EXPECT_LT(std::fabs(r - 0.3), 2.0 / 128) << i << "," << j;
      }
    }
  EXPECT_LT(wrong, 4 * 129);
}

TEST(RefinementMarks, AFieldThatNeverChangesRefinesNothing) {
  Levels l(9, 9, 2);
  const FieldValue flat = [](std::size_t, const PointAt&, long long) { return 3.0; };
  EXPECT_TRUE(marked_cells(l, 0, {{MarkRule::Kind::categorical, 0}, {MarkRule::Kind::relative, 1e-3}}, 4, flat).empty());
  // A change in one slice of the other axes marks the cell.
  const FieldValue one_slice = [](std::size_t, const PointAt& at, long long s) { return s == 2 && at.index == 40 ? 1.0 : 0.0; };
  EXPECT_EQ(marked_cells(l, 0, {{MarkRule::Kind::categorical, 0}}, 4, one_slice).size(), 4u);  // the 4 cells around point 40
}

}  // namespace
}  // namespace odeatlas::refine

// An adaptive scan's levels (src/refine/refinement_levels.hpp): which points each level
// computes, that none is computed twice, and that the marks alone decide them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <set>

#include "src/refine/refinement_levels.hpp"
#include "src/refine/refinement_marks.hpp"

namespace odeatlas::refine {
namespace {

TEST(RefinementLevels, OneMarkedCellGetsItsBlockAndSharesItsCorners) {
  Levels l(3, 3, 2);
  EXPECT_EQ(l.point_count(0), 9);
  EXPECT_EQ(l.cells(0).size(), 4u);
  EXPECT_EQ(l.add(1, {{1, 0}}), 1);
  EXPECT_EQ(l.count(), 2);
  EXPECT_EQ(l.batch_count(), 1);
  EXPECT_EQ(l.level_of(1), 1);
  EXPECT_EQ(l.size_a(1), 5);
  // The 3 x 3 points of the cell's block at level 1 less its 4 corners, computed at level 0.
  EXPECT_EQ(l.point_count(1), 5);
  const std::vector<LatticeIndex> cells = l.cells(1);
  ASSERT_EQ(cells.size(), 4u);
  EXPECT_EQ(cells.front(), (LatticeIndex{2, 0}));
  EXPECT_EQ(cells.back(), (LatticeIndex{3, 1}));
  EXPECT_TRUE(l.is_cell(1, {3, 1}));
  EXPECT_FALSE(l.is_cell(1, {1, 1}));
  // Every corner of every level-1 cell is a computed point; the cell's corners are level 0's.
  for (const LatticeIndex& c : cells)
    for (const LatticeIndex& p : {c, LatticeIndex{c.i + 1, c.j}, LatticeIndex{c.i, c.j + 1}, LatticeIndex{c.i + 1, c.j + 1}})
      ASSERT_TRUE(l.find(1, p)) << p.i << "," << p.j;
  EXPECT_EQ(l.find(1, {2, 0})->batch, 0);
  EXPECT_EQ(l.find(1, {2, 0})->index, 3);  // (1, 0) of level 0, row-major
  EXPECT_EQ(l.find(1, {3, 1})->batch, 1);
  EXPECT_FALSE(l.find(1, {1, 1}));  // inside an unmarked cell
  EXPECT_FALSE(l.find(1, {5, 0}));  // outside the lattice
}

TEST(RefinementLevels, NeighboursShareTheirEdgesMidpoints) {
  Levels l(3, 2, 2);
  EXPECT_EQ(l.new_point_count(1, {{0, 0}, {1, 0}}), 9);  // 5 + 5, the shared midpoint once
  l.add(1, {{1, 0}, {0, 0}, {1, 0}});                    // any order, repeats allowed
  EXPECT_EQ(l.point_count(1), 9);
  EXPECT_EQ(l.marked(0).size(), 2u);
}

TEST(RefinementLevels, ALaterBatchOfALevelKeepsTheEarlierOnesPoints) {
  Levels l(3, 2, 2);
  l.add(1, {{0, 0}});
  EXPECT_EQ(l.point_count(1), 5);
  // The cell below shares the edge whose midpoint (2, 1) batch 1 computed: 4 new points.
  EXPECT_EQ(l.new_point_count(1, {{1, 0}}), 4);
  EXPECT_EQ(l.add(1, {{1, 0}}), 2);
  EXPECT_EQ(l.point_count(2), 4);
  EXPECT_EQ(l.level_of(2), 1);
  EXPECT_EQ(l.find(1, {2, 1})->batch, 1);
  EXPECT_EQ(l.find(1, {3, 1})->batch, 2);
  EXPECT_EQ(l.marked(0), (std::vector<LatticeIndex>{{0, 0}, {1, 0}}));
  EXPECT_EQ(l.cells(1).size(), 8u);
  EXPECT_THROW(l.add(1, {{1, 0}}), std::invalid_argument);  // marked already
  // Together, the two batches are the one batch of both cells.
  Levels once(3, 2, 2);
  once.add(1, {{0, 0}, {1, 0}});
  for (long long i = 0; i < 5; ++i)
    for (long long j = 0; j < 3; ++j) EXPECT_EQ(bool(l.find(1, {i, j})), bool(once.find(1, {i, j}))) << i << "," << j;
}

TEST(RefinementLevels, TheMarksAloneDecideThePoints) {
  Levels a(6, 5, 2), b(6, 5, 2);
  a.add(1, {{0, 0}, {3, 2}, {4, 3}});
  b.add(1, {{4, 3}, {0, 0}, {3, 2}});
  ASSERT_EQ(a.point_count(1), b.point_count(1));
  for (long long k = 0; k < a.point_count(1); ++k) EXPECT_EQ(a.point(1, k), b.point(1, k));
  EXPECT_NO_THROW(a.add(2, {{0, 0}}));  // (0, 0) is a cell of level 1: in the block of (0, 0)
}

TEST(RefinementLevels, MarkingEverythingComputesTheFineGridOnceEach) {
  // Every cell marked at every level: the points of all batches are the finest lattice, each once.
  for (const int factor : {2, 3}) {
    Levels l(5, 4, factor);
    for (int level = 0; level < 2; ++level) l.add(level + 1, l.cells(level));
    std::set<std::pair<long long, long long>> seen;
    long long total = 0;
    for (int b = 0; b <= l.batch_count(); ++b)
      for (long long k = 0; k < l.point_count(b); ++k) {
        LatticeIndex p = l.point(b, k);
        for (int up = l.level_of(b); up < 2; ++up) p = {p.i * factor, p.j * factor};
        EXPECT_TRUE(seen.insert({p.i, p.j}).second) << "computed twice";
        ++total;
      }
    EXPECT_EQ(total, l.size_a(2) * l.size_b(2));
    for (long long i = 0; i < l.size_a(2); ++i)
      for (long long j = 0; j < l.size_b(2); ++j) {
        const auto at = l.find(2, {i, j});
        ASSERT_TRUE(at);
        EXPECT_EQ(l.find(l.level_of(at->batch), l.point(at->batch, at->index)).value().index, at->index);
      }
  }
}

TEST(RefinementLevels, OnlyUnmarkedCellsOfTheLevelBeforeCanBeMarked) {
  Levels l(3, 3, 2);
  l.add(1, {{0, 0}});
  EXPECT_THROW(l.add(2, {{3, 3}}), std::invalid_argument);  // level 1 has cells only in the block of (0, 0)
  EXPECT_THROW(l.add(3, {{0, 0}}), std::invalid_argument);  // level 2 has no cells yet
  EXPECT_NO_THROW(l.add(2, {{1, 1}}));
  EXPECT_EQ(l.count(), 3);
  EXPECT_NO_THROW(l.add(1, {{1, 1}}));  // level 0 can still grow
  EXPECT_EQ(l.count(), 3);
  EXPECT_THROW(Levels(1, 5, 2), std::invalid_argument);
  EXPECT_THROW(Levels(5, 5, 1), std::invalid_argument);
}

bool marks4(const MarkRule& r, double a, double b, double c, double d) {
  const double v[4] = {a, b, c, d};
  return marks(r, v, 4);
}

TEST(RefinementLevels, MarkRules) {
  const MarkRule same{MarkRule::Kind::categorical, 0};
  EXPECT_FALSE(marks4(same, 1, 1, 1, 1));
  EXPECT_TRUE(marks4(same, 1, 1, 2, 1));
  EXPECT_TRUE(marks4(same, 1, 1, NAN, 1));
  EXPECT_FALSE(marks4(same, NAN, NAN, NAN, NAN));
  const MarkRule absolute{MarkRule::Kind::absolute, 0.5};
  EXPECT_FALSE(marks4(absolute, 1.0, 1.2, 1.4, 1.5));
  EXPECT_TRUE(marks4(absolute, 1.0, 1.2, 1.4, 1.6));
  const MarkRule relative{MarkRule::Kind::relative, 0.1};
  EXPECT_FALSE(marks4(relative, 10.0, 10.5, 10.9, 10.2));
  EXPECT_TRUE(marks4(relative, 10.0, 10.5, 11.2, 10.2));
  const MarkRule sign{MarkRule::Kind::side, 0.0};  // the largest Lyapunov exponent's sign
  EXPECT_FALSE(marks4(sign, -0.3, -0.01, -2.0, -0.5));
  EXPECT_FALSE(marks4(sign, 0.02, 0.4, 0.1, 0.03));  // chaotic throughout, however much it varies
  EXPECT_TRUE(marks4(sign, -0.3, 0.01, -0.2, -0.5));
  EXPECT_TRUE(marks4(sign, 0.0, 0.01, 0.2, 0.5));   // 0 is on the lower side
  EXPECT_TRUE(marks4(sign, NAN, -0.1, -0.2, -0.5));
  const MarkRule side{MarkRule::Kind::side, 0.05};
  EXPECT_FALSE(marks4(side, 0.01, 0.04, -0.2, 0.05));
  EXPECT_TRUE(marks4(side, 0.01, 0.06, -0.2, 0.05));
  const double edge[3] = {1.0, 2.0, 1.0};  // an edge's points: any count
  EXPECT_TRUE(marks(absolute, edge, 3));
  EXPECT_FALSE(marks(absolute, edge, 1));
}

}  // namespace
}  // namespace odeatlas::refine

namespace odeatlas::refine {
namespace {

/// A map with a curved boundary: 1 inside the circle of radius 0.3 about (0.5, 0.45), else 0.
double disc(double x, double y) { return (x - 0.5) * (x - 0.5) + (y - 0.45) * (y - 0.45) < 0.09 ? 1.0 : 0.0; }

/// An adaptive scan of a map over [0, 1]^2 from a level 0 of n x n, its batches run to the end.
struct MapScan {
  std::function<double(double, double)> map;
  Levels levels;
  std::vector<std::vector<double>> values;  ///< per batch, per point

  MapScan(std::function<double(double, double)> m, long long n) : map(std::move(m)), levels(n, n, 2) { compute(0); }
  double coordinate(int level, long long i) const { return double(i) / double(levels.size_a(level) - 1); }
  void compute(int batch) {
    values.emplace_back();
    for (long long k = 0; k < levels.point_count(batch); ++k) {
      const LatticeIndex p = levels.point(batch, k);
      const int level = levels.level_of(batch);
      values.back().push_back(map(coordinate(level, p.i), coordinate(level, p.j)));
    }
  }
  double value(const PointAt& at) const { return values[std::size_t(at.batch)][std::size_t(at.index)]; }
  /// Runs the batches to the end: a Marker takes in the batches there are (as a resumed run's
  /// does), then each new one as it is computed; at every step it agrees with one made afresh.
  void run(int finest, bool follow) {
    const MarkRules rules{{{MarkRule::Kind::categorical, 0}}, 1, finest, follow};
    const FieldValue v = [&](std::size_t, const PointAt& at, long long) { return value(at); };
    Marker marker(rules);
    for (int b = 0; b <= levels.batch_count(); ++b) marker.take(levels, b, v);
    while (const std::optional<NextBatch> next = marker.next(levels)) {
      const std::optional<NextBatch> afresh = next_batch(levels, rules, v);
      ASSERT_TRUE(afresh);
      ASSERT_EQ(afresh->level, next->level);
      ASSERT_EQ(afresh->cells, next->cells);
      const int b = levels.add(next->level, next->cells);
      compute(b);
      marker.take(levels, b, v);
    }
    EXPECT_FALSE(next_batch(levels, rules, v));
  }
  long long problems() const {
    long long n = 0;
    for (int b = 0; b <= levels.batch_count(); ++b) n += levels.point_count(b);
    return n;
  }
  /// The composite at lattice point (i, j) of `finest`: from the finest level whose lattice
  /// point holds it, or the nearest corner of the coarsest cell around it.
  double composite(int finest, long long i, long long j) const {
    for (int level = finest; level >= 0; --level) {
      const long long scale = 1LL << (finest - level);
      const LatticeIndex corner{std::min(i / scale, levels.size_a(level) - 1), std::min(j / scale, levels.size_b(level) - 1)};
      if (const auto at = levels.find(level, corner)) return value(*at);
    }
    return NAN;
  }
};

TEST(RefinementMarks, ThreeLevelsFollowTheBoundaryAndMatchTheFineGrid) {
  // A 17 x 17 level 0 over [0, 1]^2 with three levels of factor 2: effectively 129 x 129.
  for (const bool follow : {false, true}) {
    MapScan scan(disc, 17);
    scan.run(3, follow);
    EXPECT_EQ(scan.levels.count(), 4);
    EXPECT_LT(scan.problems(), 129 * 129 / 5);  // the boundary's few percent of the plane
    if (!follow) EXPECT_EQ(scan.levels.batch_count(), 3);  // one batch per level
    // The composite disagrees with the map only in cells the boundary crosses at level 3.
    int wrong = 0;
    for (long long i = 0; i < 129; ++i)
      for (long long j = 0; j < 129; ++j) {
        const double truth = disc(scan.coordinate(3, i), scan.coordinate(3, j));
        if (scan.composite(3, i, j) != truth) {
          ++wrong;
          const double r = std::hypot(scan.coordinate(3, i) - 0.5, scan.coordinate(3, j) - 0.45);
          EXPECT_LT(std::fabs(r - 0.3), 2.0 / 128) << i << "," << j;
        }
      }
    EXPECT_LT(wrong, 4 * 129);
    // Every cell left unmarked below the finest level: its corners agree, and (followed) so do the
    // finer points on its edges with marked cells.
    for (int level = 0; level < 3; ++level)
      for (const LatticeIndex& c : scan.levels.cells(level)) {
        const auto& m = scan.levels.marked(level);
        if (std::binary_search(m.begin(), m.end(), c)) continue;
        const double v = scan.value(*scan.levels.find(level, c));
        for (const LatticeIndex& p : {LatticeIndex{c.i + 1, c.j}, LatticeIndex{c.i, c.j + 1}, LatticeIndex{c.i + 1, c.j + 1}})
          ASSERT_EQ(scan.value(*scan.levels.find(level, p)), v);
        if (!follow) continue;
        for (int k = 0; k <= 2; ++k)
          for (const LatticeIndex& p : {LatticeIndex{2 * c.i, 2 * c.j + k}, LatticeIndex{2 * c.i + 2, 2 * c.j + k},
                                        LatticeIndex{2 * c.i + k, 2 * c.j}, LatticeIndex{2 * c.i + k, 2 * c.j + 2}})
            if (const auto at = scan.levels.find(level + 1, p)) EXPECT_EQ(scan.value(*at), v) << level << ": " << c.i << "," << c.j;
      }
  }
}

/// A blob at the top with a thin stripe hanging from it down to the bottom edge: the stripe
/// (x in (0.32, 0.36)) lies between the lattice points of levels 0 and 1 (spacing 1/8, 1/16),
/// and only level 2's (1/32: x = 0.34375) fall in it.
double blob_and_stripe(double x, double y) { return (y > 0.8 && x > 0.2 && x < 0.5) || (x > 0.32 && x < 0.36) ? 1.0 : 0.0; }

TEST(RefinementMarks, FollowingTheFrontFindsABoundaryTheCornersCannotSee) {
  // With the front followed, the stripe is refined along its whole length, down through level-0
  // cells whose corners all read 0 (each reached as the cell of the finest level next to a
  // marked level-2 cell, then refined down to level 2); without, only next to the blob.
  const long long x = 11;  // the stripe's level-2 lattice column: 0.34375 * 32
  for (const bool follow : {false, true}) {
    MapScan scan(blob_and_stripe, 9);
    scan.run(3, follow);
    long long seen = 0;  // level-2 points on the stripe below the blob (y < 0.8: 26 rows)
    for (long long i = 0; i < 26; ++i) seen += scan.levels.find(2, {x, i}) ? 1 : 0;
    if (follow) {
      EXPECT_EQ(seen, 26);
      EXPECT_GT(scan.levels.batch_count(), 3);
      // The composite holds the stripe at every row of the finest lattice.
      for (long long i = 0; i <= 64; ++i) EXPECT_EQ(scan.composite(3, 2 * x, i), 1.0) << i;
    } else {
      EXPECT_LT(seen, 6);  // near the blob only
      EXPECT_EQ(scan.levels.batch_count(), 3);
    }
    EXPECT_LT(scan.problems(), 65 * 65 / 2);
  }
}

TEST(RefinementMarks, TheBatchesDependOnTheValuesAlone) {
  MapScan a(blob_and_stripe, 9), b(blob_and_stripe, 9);
  a.run(3, true);
  b.run(2, true);
  b.run(3, true);  // refined further: the same batches as the direct run
  ASSERT_EQ(a.levels.batch_count(), b.levels.batch_count());
  for (int k = 1; k <= a.levels.batch_count(); ++k) {
    EXPECT_EQ(a.levels.batch(k).level, b.levels.batch(k).level);
    EXPECT_EQ(a.levels.batch(k).cells, b.levels.batch(k).cells);
    EXPECT_EQ(a.levels.batch(k).points, b.levels.batch(k).points);
  }
}

TEST(RefinementMarks, AFieldThatNeverChangesRefinesNothing) {
  Levels l(9, 9, 2);
  const FieldValue flat = [](std::size_t, const PointAt&, long long) { return 3.0; };
  EXPECT_FALSE(next_batch(l, {{{MarkRule::Kind::categorical, 0}, {MarkRule::Kind::relative, 1e-3}}, 4, 3, true}, flat));
  // A change in one slice of the other axes marks the cell.
  const FieldValue one_slice = [](std::size_t, const PointAt& at, long long s) { return s == 2 && at.index == 40 ? 1.0 : 0.0; };
  const auto next = next_batch(l, {{{MarkRule::Kind::categorical, 0}}, 4, 3, true}, one_slice);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->level, 1);
  EXPECT_EQ(next->cells.size(), 4u);  // the 4 cells around point 40
}

}  // namespace
}  // namespace odeatlas::refine

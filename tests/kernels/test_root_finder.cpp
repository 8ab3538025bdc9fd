// The event root finder against known roots: the answer is past the crossing and within the
// tolerance of it, and a root next to either end of the bracket costs a few evaluations, not a
// bisection of the whole bracket.
#include <gtest/gtest.h>

#include <cmath>

#include "kernels/root_finder.hpp"

namespace odeatlas {
namespace {

/// g(x) = (x - root) * slope + curvature * (x - root)^2 (a root of g at `root`), counting calls.
struct Quadratic {
  double root, slope, curvature;
  mutable int calls = 0;
  double operator()(double x) const {
    ++calls;
    const double d = x - root;
    return d * (slope + curvature * d);
  }
};

struct Case {
  double root, slope, curvature;
};

void expect_located(const Case& c, double width, int most_calls) {
  const Quadratic g{c.root, c.slope, c.curvature};
  const double a = 0.0, b = 1.0;
  const double x = locate_sign_change(g, a, b, g(a), g(b), width);
  const int calls = g.calls - 2;
  SCOPED_TRACE(::testing::Message() << "root " << c.root << " slope " << c.slope << " curvature " << c.curvature);
  // Past the crossing (on g(b)'s side, or on the root), and within the tolerance of it.
  EXPECT_TRUE(g(x) == 0.0 || (g(x) < 0) == (g(b) < 0)) << x;
  EXPECT_GE(x, c.root);
  EXPECT_LE(x - c.root, width) << x;
  EXPECT_LE(calls, most_calls);
}

TEST(RootFinder, FindsRootsAnywhereInTheBracketInFewEvaluations) {
  const double width = 1e-9;
  // Roots in the middle, near either end and within the tolerance of an end, with the
  // function curving either way (the secant undershoots or overshoots).
  const double roots[] = {0.5, 0.335, 1e-3, 1e-7, 3e-10, 1 - 1e-3, 1 - 1e-7, 1 - 3e-10};
  const double curvatures[] = {0.0, 0.5, -0.5, 0.9, -0.9};
  for (double root : roots)
    for (double curvature : curvatures)
      for (double slope : {1.0, -1.0}) expect_located({root, slope, slope * curvature}, width, 8);
}

TEST(RootFinder, ARootNextToAnEndIsNotBisectedFromTheOtherEnd) {
  // The case that cost some 30 evaluations an event on the valve benchmark: the secant puts
  // the point right next to the end whose value is already small, and a guard relative to the
  // bracket pushed it away; bisecting [0, 1] down to 1e-10 would take 33 evaluations.
  for (double root : {1e-6, 1e-8, 2e-10}) expect_located({root, -1.0, 0.3}, 1e-10, 6);
}

TEST(RootFinder, AToleranceBelowRoundingNarrowsTheBracketToAdjacentNumbers) {
  // A secant point that rounds onto an end must not end the search early.
  for (double curvature : {0.0, 0.5, -0.5}) {
    const Quadratic g{0.3, 1.0, curvature};
    const double x = locate_sign_change(g, 0.0, 1.0, g(0.0), g(1.0), 1e-300);
    EXPECT_GE(x, 0.3);
    EXPECT_LE(x - 0.3, 4 * 0x1p-53) << "curvature " << curvature;
    EXPECT_LE(g.calls - 2, 200);
  }
}

TEST(RootFinder, StaysBoundedOnAFunctionFlatAtItsRoot) {
  // g = (x - r)^3: no superlinear convergence for false position; the forced bisection bounds it.
  struct Cubic {
    mutable int calls = 0;
    double operator()(double x) const {
      ++calls;
      const double d = x - 0.3;
      return d * d * d;
    }
  } g;
  const double width = 1e-12;
  const double x = locate_sign_change(g, 0.0, 1.0, g(0.0), g(1.0), width);
  EXPECT_GE(x, 0.3 - 1e-15);
  EXPECT_LE(x - 0.3, width);
  EXPECT_LE(g.calls - 2, 4 * 40 + 4);  // 4 log2(1 / width)
}

}  // namespace
}  // namespace odeatlas

// The ticks of a map's axis: round coordinates placed where they lie along the axis.
#include <gtest/gtest.h>

#include <cmath>

#include "src/render/axis_ticks.hpp"

namespace odeatlas {
namespace {

GridAxis numeric(std::vector<double> values) {
  GridAxis a;
  a.name = "x";
  a.size = values.size();
  a.values = std::move(values);
  return a;
}

std::vector<double> spaced(double a, double b, int n, bool logarithmic = false) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) {
    const double x = a + (b - a) * i / (n - 1);
    v.push_back(logarithmic ? std::pow(10.0, x) : x);
  }
  return v;
}

std::vector<std::string> texts(const std::vector<AxisTick>& ticks) {
  std::vector<std::string> out;
  for (const AxisTick& t : ticks) out.push_back(t.text);
  return out;
}

TEST(AxisTicks, RoundValuesOfTheGrazingWindow) {
  // fig4's axes read 0.2502, 0.5005, 0.7498 and 7.751, 8.501, 9.249 at the quarter points before
  const GridAxis y20 = numeric(spaced(0.0, 1.0, 1024)), y30 = numeric(spaced(7.0, 10.0, 1024));
  EXPECT_EQ(texts(axis_ticks(y20)), (std::vector<std::string>{"0.0", "0.2", "0.4", "0.6", "0.8", "1.0"}));
  EXPECT_EQ(texts(axis_ticks(y30)), (std::vector<std::string>{"7", "8", "9", "10"}));
  for (const GridAxis* a : {&y20, &y30})
    for (const AxisTick& t : axis_ticks(*a)) EXPECT_NEAR(a->coordinate(t.index), std::stod(t.text), 1e-12) << t.text;
  EXPECT_NEAR(axis_ticks(y20)[1].index, 0.2 * 1023, 1e-9);
}

TEST(AxisTicks, UnevenlySpacedCoordinatesPlaceTicksBetweenEntries) {
  const GridAxis omega = numeric(spaced(-0.3, 0.3, 48, true));  // the demo's logspace, 0.501 .. 1.995
  const std::vector<AxisTick> ticks = axis_ticks(omega);
  EXPECT_EQ(texts(ticks), (std::vector<std::string>{"0.6", "0.8", "1.0", "1.2", "1.4", "1.6", "1.8"}));
  for (const AxisTick& t : ticks) EXPECT_NEAR(omega.coordinate(t.index), std::stod(t.text), 1e-12) << t.text;
  EXPECT_GT(ticks[2].index, 23.0);  // 10^0 lies between entries 23 and 24 (10^-0.0064, 10^0.0064)
  EXPECT_LT(ticks[2].index, 24.0);
}

TEST(AxisTicks, DescendingCoordinatesAndAxesWithoutThem) {
  const std::vector<AxisTick> down = axis_ticks(numeric(spaced(5.0, 0.0, 11)));
  EXPECT_EQ(texts(down), (std::vector<std::string>{"0", "1", "2", "3", "4", "5"}));
  EXPECT_DOUBLE_EQ(down.front().index, 10.0);
  GridAxis members;
  members.name = "member";
  members.size = 10;
  EXPECT_EQ(texts(axis_ticks(members)), (std::vector<std::string>{"0", "2", "4", "6", "8"}));
  GridAxis names = members;
  names.size = 2;
  names.labels = {"y1", "y2"};
  EXPECT_EQ(texts(axis_ticks(names)), (std::vector<std::string>{"y1", "y2"}));
  EXPECT_TRUE(std::isnan(numeric({0.0, 2.0, 1.0}).index_of(0.5)));  // not monotonic: no placement
}

TEST(AxisTicks, TitlesNameTheCoordinateAndItsUnits) {
  GridAxis a = numeric(spaced(0.0, 1.0, 3));
  a.name = "y2";
  a.unit = "state";
  EXPECT_EQ(a.title(), "y2 [state]");
  a.initial_state = true;
  EXPECT_EQ(a.title(), "y2(0) [state]");
}

}  // namespace
}  // namespace odeatlas

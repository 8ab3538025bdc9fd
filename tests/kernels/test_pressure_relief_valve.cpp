// The pressure relief valve (founding paper, Sects. 6-7): its impact sequence against a much
// tighter DOPRI5 run, its equilibrium, and the paper's Fig. 3 — which of y30 = 8.66 and 8.58
// shows the grazing G^0 and which G^2.
#include <gtest/gtest.h>

#include <cmath>

#include "models/pressure_relief_valve.hpp"
#include "tests/kernels/test_support.hpp"

namespace odeatlas {
namespace {

using models::PressureReliefValve;
using testing::run;
using testing::tolerances;

const std::vector<double> paper_parameters{1.25, 10.0, 20.0, 0.3, 0.8};  // kappa, delta, beta, q, r

template <class Method>
testing::Run<PressureReliefValve, Method> trace(double y30, int impacts, double tol) {
  Protocol p;
  p.t_end = 100.0;
  p.stop_event = 0;
  p.stop_count = impacts;
  return run<Method, PressureReliefValve>(paper_parameters, {0.0, 0.4, y30}, p, tolerances<3>(tol, tol));
}

TEST(PressureReliefValve, ImpactsMatchATighterHigherOrderRun) {
  for (double y30 : {8.66, 8.58, 9.3}) {
    const auto a = trace<CashKarp45>(y30, 5, 1e-10);
    const auto ref = trace<DormandPrince54>(y30, 5, 1e-13);
    const auto ia = a.log.of_kind(0), ir = ref.log.of_kind(0);
    ASSERT_EQ(ia.size(), 5u);
    ASSERT_EQ(ir.size(), 5u);
    for (int k = 0; k < 5; ++k) {
      EXPECT_NEAR(ia[k].t, ir[k].t, 1e-7) << y30 << " impact " << k;
      for (int c = 1; c < 3; ++c) EXPECT_NEAR(ia[k].y[c], ir[k].y[c], 1e-7) << y30 << " impact " << k;
      EXPECT_LT(ia[k].y[1], 0.0);          // arriving at the seat
      EXPECT_NEAR(ia[k].y[0], 0.0, 1e-7);  // on it
    }
  }
}

TEST(PressureReliefValve, EquilibriumIsAFixedPoint) {
  // The equilibrium (0.094424, 0, 10.094424) is a saddle-focus (eigenvalues 1.454 +- 3.495i,
  // -4.455): started on it, the valve stays there, its right-hand side vanishing.
  const double y1 = 0.0944238;  // solves y1 sqrt(y1 + delta) = q to 1e-7
  const std::vector<double> p{1.25, 10.0, 20.0, 0.3, 0.8};
  const PressureReliefValve m(p.data());
  Vec<3> f;
  m.rhs(0.0, Vec<3>{{y1, 0.0, y1 + 10.0}}, f);
  EXPECT_NEAR(f[0], 0.0, 1e-15);
  EXPECT_NEAR(f[1], 0.0, 1e-12);
  EXPECT_NEAR(f[2], 0.0, 2e-5);
  Protocol pr;
  pr.t_end = 0.5;
  const auto r = run<DormandPrince54, PressureReliefValve>(p, {y1, 0.0, y1 + 10.0}, pr, tolerances<3>(1e-12, 1e-12));
  EXPECT_EQ(r.state.event_count[0], 0);
  EXPECT_NEAR(r.state.y[0], y1, 1e-5);
}

TEST(PressureReliefValve, Figure3GrazingOrders) {
  // y30 = 8.66: the first return to the seat is already (nearly) grazing: G^0.
  const auto g0 = trace<DormandPrince54>(8.66, 2, 1e-12);
  const auto impacts0 = g0.log.of_kind(0);
  ASSERT_GE(impacts0.size(), 1u);
  EXPECT_LT(std::fabs(impacts0[0].y[1]), 0.1);          // arrives with almost no velocity
  EXPECT_TRUE(g0.log.of_kind(1).empty() || g0.log.of_kind(1)[0].t > impacts0[0].t);
  // y30 = 8.58: two transversal impacts, then a minimum of y1 just above the seat: G^2.
  const auto g2 = trace<DormandPrince54>(8.58, 3, 1e-12);
  const auto impacts2 = g2.log.of_kind(0), turns2 = g2.log.of_kind(1);
  ASSERT_GE(impacts2.size(), 2u);
  EXPECT_GT(std::fabs(impacts2[0].y[1]), 0.3);
  EXPECT_GT(std::fabs(impacts2[1].y[1]), 0.3);
  ASSERT_FALSE(turns2.empty());
  EXPECT_GT(turns2[0].t, impacts2[1].t);
  EXPECT_LT(turns2[0].y[0], 0.01);   // the valve only touches (grazes) the seat
  EXPECT_GT(turns2[0].y[0], 0.0);
}

}  // namespace
}  // namespace odeatlas

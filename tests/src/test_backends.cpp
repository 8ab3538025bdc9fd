// The CPU backend: a batch gives what one-at-a-time integration gives, whatever the thread
// count, and a bad problem only marks itself.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "kernels/batch.hpp"
#include "kernels/methods/all_methods.hpp"
#include "models/bouncing_ball.hpp"
#include "models/lorenz.hpp"
#include "models/pressure_relief_valve.hpp"
#include "src/backends/model_entry.hpp"
#include "src/model_description.hpp"
#include "src/backends/backend.hpp"
#include "src/backends/watched_events.hpp"
#include "tests/kernels/test_support.hpp"

namespace odeatlas {
namespace {

BatchRequest harmonic_batch(long long n) {
  BatchRequest rq;
  rq.model = "harmonic";
  rq.solver.method = "dopri5";
  rq.solver.rtol = {1e-10};
  rq.solver.atol = {1e-10};
  rq.protocol.section_period = 1.0;
  rq.protocol.transient_periods = 1;
  rq.protocol.recorded_periods = 3;
  rq.protocol.t_end = 4.0;
  rq.count = n;
  rq.outputs.add(Output::sections);
  rq.outputs.add(Output::maxima).add(Output::minima);
  for (long long i = 0; i < n; ++i) rq.params.push_back(0.5 + 0.01 * double(i));
  rq.y0.assign(static_cast<std::size_t>(2 * n), 0.0);
  for (long long i = 0; i < n; ++i) rq.y0[static_cast<std::size_t>(i)] = 1.0;  // y1 = 1, y2 = 0
  return rq;
}

TEST(CpuBackend, BatchMatchesExactSolutionAndLayout) {
  const long long n = 300;
  const BatchRequest rq = harmonic_batch(n);
  BatchResult r;
  make_cpu_backend()->run(rq, r);
  ASSERT_EQ(r.get<Output::status>().size(), std::size_t(n));
  for (long long i = 0; i < n; ++i) {
    const double w = rq.params[static_cast<std::size_t>(i)];
    EXPECT_EQ(r.get<Output::status>()[i], int(Status::completed));
    EXPECT_NEAR(r.get<Output::final_state>()[i], std::cos(4 * w), 1e-8);
    EXPECT_NEAR(r.get<Output::final_state>()[n + i], -w * std::sin(4 * w), 1e-8);
    for (int k = 0; k < 3; ++k) {  // samples at t = 2, 3, 4: [sample][component][problem]
      EXPECT_NEAR(r.get<Output::sections>()[(k * 2 + 0) * n + i], std::cos((k + 2) * w), 1e-8);
      EXPECT_NEAR(r.get<Output::sections>()[(k * 2 + 1) * n + i], -w * std::sin((k + 2) * w), 1e-8);
    }
    EXPECT_LE(r.get<Output::maxima>()[i], 1.0 + 1e-9);
    EXPECT_GT(r.get<Output::accepted>()[i], 0);
    EXPECT_GE(r.get<Output::rhs_evaluations>()[i], 6 * r.get<Output::accepted>()[i]);
  }
}

TEST(CpuBackend, AStreamComputesEachBatchOnceAsRunWould) {
  // Backend::run_stream by default: every batch the stream hands out, in turn, its result that
  // of run(), handed back with its own tag; nothing asked after next() said none is left.
  struct Batches final : BatchStream {
    std::vector<BatchRequest> all;
    std::size_t handed = 0, asked_after_end = 0;
    std::vector<long long> tags;
    std::vector<BatchResult> results;
    long long largest_batch() const override { return 40; }
    long long batch_count() const override { return static_cast<long long>(all.size()); }
    bool next(BatchRequest& rq, long long& tag) override {
      if (handed >= all.size()) {
        ++asked_after_end;
        return false;
      }
      rq = all[handed];
      tag = 100 + static_cast<long long>(handed++);
      return true;
    }
    void done(long long tag, BatchRequest&& rq, BatchResult&& r, double seconds) override {
      EXPECT_EQ(rq.count, all[static_cast<std::size_t>(tag - 100)].count);
      EXPECT_GE(seconds, 0.0);
      tags.push_back(tag);
      results.push_back(std::move(r));
    }
  } stream;
  for (const long long n : {40, 17, 33}) stream.all.push_back(harmonic_batch(n));
  make_cpu_backend()->run_stream(stream);
  EXPECT_EQ(stream.tags, (std::vector<long long>{100, 101, 102}));
  EXPECT_EQ(stream.asked_after_end, 1u);
  ASSERT_EQ(stream.results.size(), 3u);
  for (std::size_t b = 0; b < 3; ++b) {
    BatchResult alone;
    make_cpu_backend()->run(stream.all[b], alone);
    EXPECT_EQ(stream.results[b].get<Output::final_state>(), alone.get<Output::final_state>());
    EXPECT_EQ(stream.results[b].get<Output::sections>(), alone.get<Output::sections>());
  }
}

TEST(CpuBackend, ResultDoesNotDependOnThreadCount) {
  const BatchRequest rq = harmonic_batch(97);
  BatchResult a, b;
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  make_cpu_backend()->run(rq, a);
  omp_set_num_threads(std::max(2, threads));
  make_cpu_backend()->run(rq, b);
  omp_set_num_threads(threads);
  EXPECT_EQ(a.get<Output::final_state>(), b.get<Output::final_state>());
  EXPECT_EQ(a.get<Output::sections>(), b.get<Output::sections>());
  EXPECT_EQ(a.get<Output::accepted>(), b.get<Output::accepted>());
}

TEST(CpuBackend, BadProblemsOnlyMarkThemselves) {
  BatchRequest rq;
  rq.model = "lorenz";
  rq.solver.rtol = {1e-9};
  rq.solver.atol = {1e-9};
  rq.solver.max_steps = 20000;
  rq.protocol.t_end = 5.0;
  rq.count = 4;
  // sigma, rho, beta rows; problem 1 has a NaN parameter, problem 2 an exploding rho.
  rq.params = {10, NAN, 10, 10, /**/ 28, 28, 1e200, 28, /**/ 8.0 / 3, 8.0 / 3, 8.0 / 3, 8.0 / 3};
  rq.y0 = {1, 1, 1, 1e300, /**/ 1, 1, 1, 1e300, /**/ 1, 1, 1, 1e300};
  BatchResult r;
  make_cpu_backend()->run(rq, r);
  EXPECT_EQ(r.get<Output::status>()[0], int(Status::completed));
  EXPECT_NE(r.get<Output::status>()[1], int(Status::completed));
  EXPECT_NE(r.get<Output::status>()[2], int(Status::completed));
  EXPECT_NE(r.get<Output::status>()[3], int(Status::completed));
  EXPECT_EQ(r.get<Output::status>()[1], int(Status::non_finite));
}

TEST(CpuBackend, BatchEqualsDirectIntegrationAndCountsEvents) {
  BatchRequest rq;
  rq.model = "bouncing_ball";
  rq.solver.method = "rkck45";
  rq.solver.rtol = {1e-10};
  rq.solver.atol = {1e-10};
  rq.protocol.t_end = 3.0;
  rq.count = 5;
  rq.params = {9.81, 9.81, 9.81, 9.81, 9.81, /**/ 0.5, 0.6, 0.7, 0.8, 0.9};
  rq.y0 = {1, 1, 1, 1, 1, /**/ 0, 0, 0, 0, 0};
  BatchResult r;
  make_cpu_backend()->run(rq, r);
  SolverSettings<2> cfg = testing::tolerances<2>(1e-10, 1e-10);
  cfg.events.probes = 0;  // what the batch's default resolves to for the ball's affine impact (rkck45)
  for (int i = 0; i < 5; ++i) {
    const double params[2] = {9.81, rq.params[5 + i]};
    const auto direct = testing::run<CashKarp45, models::BouncingBall>({params[0], params[1]}, {1.0, 0.0}, rq.protocol, cfg);
    EXPECT_EQ(r.get<Output::final_state>()[i], direct.state.y[0]);
    EXPECT_EQ(r.get<Output::final_state>()[5 + i], direct.state.y[1]);
    EXPECT_EQ(r.get<Output::event_counts>()[i], direct.state.event_count[0]);
    EXPECT_GT(r.get<Output::event_counts>()[i], 1);
  }
}

TEST(Backends, WatchedEventsAreThoseTheBatchNeeds) {
  const auto& events = models::PressureReliefValve::events;  // impact (an affect), turn (none)
  auto mask = [&](OutputSet outputs, int stop_event, bool all = false) {
    SolverOptions o;
    o.watch_all_events = all;
    Protocol p;
    p.stop_event = stop_event;
    return watched_events(events, 2, o, outputs, p);
  };
  EXPECT_EQ(mask({Output::status, Output::event_state}, 0), 1u);  // the grazing protocol
  EXPECT_EQ(mask({Output::status}, -1), 1u);                     // the impact law is the dynamics
  EXPECT_EQ(mask({Output::status}, 1), 3u);                      // stopping at a turn
  EXPECT_EQ(mask({Output::status, Output::event_counts}, 0), ~0u);
  EXPECT_EQ(mask({Output::status, Output::event_time}, -1), ~0u);  // the last of any event
  EXPECT_EQ(mask({Output::status}, 0, true), ~0u);
}

TEST(Backends, EventProbesByDefaultOnlyWhereTheDipTestIsNotEnough) {
  const auto& valve = models::PressureReliefValve::events;  // both affine
  auto probes = [](const char* method, const EventSpec* events, int count, unsigned watched, int set = -1) {
    SolverOptions o;
    o.method = method;
    o.events.probes = set;
    return resolved_event_probes(o, events, count, watched);
  };
  EXPECT_EQ(SolverOptions{}.events.probes, -1);  // the default is resolved, not 1
  EXPECT_EQ(probes("rkck45", valve, 2, ~0u), 0);  // the Hermite cubic, affine events: the dip test sees all
  EXPECT_EQ(probes("rk4", valve, 2, 1u), 0);
  EXPECT_EQ(probes("dopri5", valve, 2, ~0u), 1);  // its own quartic extension
  EXPECT_EQ(probes("rkck45", valve, 2, ~0u, 3), 3);  // as set
  static constexpr EventSpec curved[] = {{"affine", Direction::both, "", true, true}, {"curved", Direction::both, "", true, false}};
  EXPECT_EQ(probes("rkck45", curved, 2, ~0u), 1);
  EXPECT_EQ(probes("rkck45", curved, 2, 1u), 0);  // the curved one not watched
  EXPECT_EQ(probes("rkck45", nullptr, 0, ~0u), 1);  // no events: the words of atlases before
}

TEST(CpuBackend, AnUnwatchedDetectionChangesOnlyWhereItsLandingsWere) {
  // The grazing protocol over a few initial velocities: without "turn" the impact states are
  // those with it to the tolerance, in fewer steps (no landings on turns).
  BatchRequest rq;
  rq.model = "pressure_relief_valve";
  rq.solver.rtol = {1e-10};
  rq.solver.atol = {1e-10};
  rq.protocol.t_end = 200.0;
  rq.protocol.stop_event = 0;
  rq.protocol.stop_count = 2;
  rq.outputs = {Output::status, Output::event_state};
  const int n = 64;
  rq.count = n;
  for (double p : {1.25, 10.0, 20.0, 0.3, 0.8})
    for (int i = 0; i < n; ++i) rq.params.push_back(p);
  rq.y0.assign(3 * n, 0.0);
  for (int i = 0; i < n; ++i) {
    rq.y0[n + i] = double(i) / (n - 1);   // y2 in [0, 1]
    rq.y0[2 * n + i] = 7.5 + 2.5 * i / n;  // y3 in [7.5, 10)
  }
  BatchResult lean, all;
  make_cpu_backend()->run(rq, lean);
  rq.solver.watch_all_events = true;
  make_cpu_backend()->run(rq, all);
  long long lean_steps = 0, all_steps = 0;
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(lean.get<Output::status>()[i], static_cast<int>(Status::event_limit));
    EXPECT_EQ(lean.get<Output::status>()[i], all.get<Output::status>()[i]);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(lean.get<Output::event_state>()[c * n + i], all.get<Output::event_state>()[c * n + i], 1e-9) << i;
    lean_steps += lean.get<Output::accepted>()[i];
    all_steps += all.get<Output::accepted>()[i];
  }
  EXPECT_LT(lean_steps, all_steps);
}

TEST(CpuBackend, TraceRowsAndCut) {
  TraceRequest rq;
  rq.model = "bouncing_ball";
  rq.params = {9.81, 0.8};
  rq.y0 = {1.0, 0.0};
  rq.protocol.t_end = HUGE_VAL;
  rq.protocol.stop_event = 0;
  rq.protocol.stop_count = 3;
  rq.solver.rtol = {1e-10};
  rq.solver.atol = {1e-10};
  const TraceResult r = make_cpu_backend()->trace(rq);
  ASSERT_EQ(r.kinds.size(), 4u);  // three impacts and the end
  EXPECT_EQ(r.kinds[0], 0);
  EXPECT_EQ(r.kinds[3], int(trace_end));
  EXPECT_EQ(r.status, int(Status::event_limit));
  rq.steps = true;
  rq.max_rows = 5;
  const TraceResult cut = make_cpu_backend()->trace(rq);
  EXPECT_EQ(cut.kinds.size(), 5u);
  EXPECT_GT(cut.rows_produced, 5);
}

TEST(Backends, UnknownBackendIsRejected) { EXPECT_THROW(make_backend("fpga"), std::invalid_argument); }

// Each model's units provide a batch per method, plain and (only with a variational equation)
// variational, and a plain trace per method, for each backend of the build.
TEST(ModelEntries, EveryModelHasItsEntriesAndNoOthers) {
  ASSERT_EQ(model_entries().size(), 6u);
  for (const ModelEntry& e : model_entries()) {
    EXPECT_EQ(e.info.variational, e.info.events.empty()) << e.info.name;  // no built-in model opts out
    for (int m = 0; m < method_count; ++m) {
      EXPECT_NE(e.cpu_batch[m][0], nullptr) << e.info.name;
      EXPECT_EQ(e.cpu_batch[m][1] != nullptr, e.info.variational) << e.info.name;
      EXPECT_NE(e.cpu_trace[m], nullptr) << e.info.name;
#ifdef ODEATLAS_HAVE_CUDA
      EXPECT_NE(e.cuda_batch[m][0], nullptr) << e.info.name;
      EXPECT_EQ(e.cuda_batch[m][1] != nullptr, e.info.variational) << e.info.name;
      EXPECT_NE(e.cuda_trace[m], nullptr) << e.info.name;
#endif
    }
  }
  EXPECT_EQ(model_entry("lorenz").info.dimension, 3);
  EXPECT_THROW(model_entry("no_such_model"), std::invalid_argument);
  EXPECT_EQ(method_index("dopri5"), 2);
  EXPECT_EQ(method_index("euler"), -1);
}

/// A model without events that has no variational equation (its right-hand side need not
/// compile on dual numbers).
struct WithoutTangent {
  static constexpr const char* name = "without_tangent";
  static constexpr const char* description = "y' = -y, declining the variational equation";
  static constexpr int dimension = 1;
  static constexpr ParameterSpec parameters[] = {{"k", 1.0, "1/time", "rate"}};
  static constexpr bool variational_equation = false;
  double k;
  explicit WithoutTangent(const double* p) : k(p[0]) {}
  void rhs(double, const Vec<1>& y, Vec<1>& dy) const { dy[0] = -k * y[0]; }
};

TEST(ModelEntries, AModelMayDeclineTheVariationalEquation) {
  static_assert(!has_variational_equation_v<WithoutTangent>);
  static_assert(has_variational_equation_v<models::Lorenz> && !has_variational_equation_v<models::BouncingBall>);
  const ModelInfo info = describe<WithoutTangent>();
  EXPECT_FALSE(info.variational);
  EXPECT_EQ(info.no_variational_reason, "the model says its right-hand side has none");
  EXPECT_EQ(describe<models::BouncingBall>().no_variational_reason, "a model with events");
  BatchRequest rq;  // a variational batch of a model without one is refused, naming why
  rq.model = "bouncing_ball";
  rq.outputs.add(Output::lyapunov);
  BatchResult r;
  try {
    make_cpu_backend()->run(rq, r);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("a model with events"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace odeatlas


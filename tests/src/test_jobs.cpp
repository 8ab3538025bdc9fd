// Job files: every malformed case names the key and its line; overrides; the scan space's
// tiles cover every problem once; axes and ensembles map to the right parameters and states.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <set>

#include "src/backends/backend.hpp"
#include "src/fields/field_table.hpp"
#include "src/model_catalog.hpp"
#include "src/job/job_parser.hpp"
#include "src/job/resolved_settings.hpp"
#include "src/scan/batch_request.hpp"
#include "src/scan/counter_rng.hpp"
#include "src/scan/scan_space.hpp"
#include "src/util/errors.hpp"
#include "src/util/rational.hpp"

namespace odeatlas {
namespace {

const std::string base = R"(model = "duffing"
[parameters]
k = 0.1
[[axes]]
name = "a"
linspace = [0.0, 1.0, 5]
[[axes]]
name = "omega"
values = [0.5, 1.0, 2.0]
[solver]
rtol = 1e-9
[protocol]
section_period = 6.0
transient_periods = 2
recorded_periods = 3
[output]
fields = ["status", "sections"]
tile_size = 4
)";

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    parse_job(text, "job.toml", sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(Jobs, ParsesTheBaseJob) {
  const Job j = parse_job(base, "job.toml");
  EXPECT_EQ(j.model, "duffing");
  EXPECT_DOUBLE_EQ(j.parameters[0], 0.1);  // k
  EXPECT_DOUBLE_EQ(j.parameters[1], 1.0);  // b: the model's default
  ASSERT_EQ(j.axes.size(), 2u);
  EXPECT_EQ(j.axes[0].values[0], (std::vector<double>{0.0, 0.25, 0.5, 0.75, 1.0}));
  EXPECT_EQ(j.protocol.t_end, 30.0);
  EXPECT_EQ(j.tile_size, 4);
  EXPECT_EQ(j.hash.size(), 16u);
}

struct BadCase {
  std::string from, to, needle;
};

TEST(Jobs, MalformedJobsNameKeyAndLine) {
  const std::vector<BadCase> cases = {
      {"model = \"duffing\"", "model = \"duffin\"", "job.toml:1: model: unknown model 'duffin'"},
      {"k = 0.1", "kk = 0.1", "job.toml:3: parameters.kk: model duffing has no parameter 'kk'"},
      {"k = 0.1", "k = \"x\"", "job.toml:3: parameters.k: expected a number, got a string"},
      {"k = 0.1", "k = nan", "job.toml:3: parameters.k: must be finite"},
      {"linspace = [0.0, 1.0, 5]", "linspace = [0.0, 1.0, 0]", "job.toml:6: axes[0].linspace: count must be a whole number >= 1, got 0"},
      {"linspace = [0.0, 1.0, 5]", "linspace = [0.0, 1.0, 1e9]", "job.toml:6: axes[0].linspace: count 1000000000 is above 1e+08"},
      {"linspace = [0.0, 1.0, 5]", "logspace = [300, 400, 5]", "job.toml:6: axes[0].logspace: value 1 of 5 is inf"},
      {"linspace = [0.0, 1.0, 5]", "linspace = [0.0, 1.0, 1e6]\n[ensemble]\ncount = 100000\n[ensemble.ranges]\ny1 = [0, 1]",
       "the axes and ensemble make 3e+11 problems (their product); one atlas holds at most 1e+11"},
      {"values = [0.5, 1.0, 2.0]", "values = []", "job.toml:9: axes[1].values: is empty"},
      {"name = \"omega\"", "name = \"omegaa\"", "job.toml:8: axes[1].name: 'omegaa' is neither a parameter"},
      {"name = \"omega\"", "name = \"a\"", "job.toml:7: axes[1]: 'a' is already varied by another axis"},
      {"rtol = 1e-9", "rtol = -1e-9", "job.toml:11: solver.rtol: tolerances must be >= 0"},
      {"rtol = 1e-9", "rtol = [1e-9, 1e-9, 1e-9]", "job.toml:11: solver.rtol: give one value or 2"},
      {"rtol = 1e-9", "rtoll = 1e-9", "job.toml:11: solver.rtoll: unknown solver setting"},
      {"rtol = 1e-9", "safety = 7", "job.toml:11: solver.safety"},
      {"transient_periods = 2", "transient_periods = -2", "job.toml:14: protocol.transient_periods: -2 is out of range"},
      {"transient_periods = 2", "transient = 2", "job.toml:14: protocol.transient: unknown key"},
      {"recorded_periods = 3\n", "", "protocol.recorded_periods: is required with section_period"},
      {"fields = [\"status\", \"sections\"]", "fields = [\"status\", \"poincare\"]", "job.toml:17: output.fields: unknown field 'poincare'"},
      {"fields = [\"status\", \"sections\"]", "fields = [\"event_counts\"]", "has no events"},
      {"tile_size = 4", "tile_size = 0", "job.toml:18: output.tile_size: 0 is out of range"},
      {"tile_size = 4", "tile_size = 4.5", "output.tile_size: expected an integer, got a float"},
      {"[output]", "[outptu]", "job.toml:16: outptu: unknown key"},
      {"section_period = 6.0", "section_period = [", "job.toml:14: not valid TOML"},
      {"section_period = 6.0", "section_period = 0", "protocol.section_period: must be > 0"},
  };
  for (const BadCase& c : cases) {
    const std::string msg = error_of(replace(base, c.from, c.to));
    EXPECT_NE(msg.find(c.needle), std::string::npos) << "case '" << c.to << "' gave: " << msg;
  }
  EXPECT_NE(error_of("model = \"lorenz\"\n[protocol]\nt0 = 0\n").find("protocol.t_end: is required"), std::string::npos);
  const std::string prv = "model = \"pressure_relief_valve\"\n[parameters]\nr = 1.2\n[protocol]\nt_end = 1\n";
  EXPECT_NE(error_of(prv).find("job.toml:3: parameters.r: r = 1.2 is outside the physical range [0, 1]"), std::string::npos);
  const std::string prv_axis = "model = \"pressure_relief_valve\"\n[[axes]]\nname = \"beta\"\nlinspace = [-1, 1, 3]\n[protocol]\nt_end = 1\n";
  EXPECT_NE(error_of(prv_axis).find("axes[0]: beta = -1 is outside the physical range (0, inf]"), std::string::npos);
  EXPECT_NE(error_of("[protocol]\nt_end = 1\n").find("model: is required"), std::string::npos);
  EXPECT_NE(error_of("model = \"bouncing_ball\"\n[protocol]\nt_end = 1\nstop_event = \"bounce\"\n").find("protocol.stop_event"),
            std::string::npos);
  EXPECT_NE(error_of("model = \"harmonic\"\n[protocol]\nt_end = 1\n[ensemble]\ncount = 3\n[ensemble.ranges]\ny1 = [1, 0]\n")
                .find("ensemble.ranges.y1: expected [low, high]"),
            std::string::npos);
}

TEST(Jobs, AxisNamesStayClearOfTheAtlasRootNames) {
  // An atlas holds its fields, the coordinate variables of its dimensions and /progress side by
  // side at its root (netCDF-4): an axis (a model's parameter or state) may take none of their names.
  for (const char* taken : {"period", "status", "max", "member", "component", "section_time", "event", "progress"})
    EXPECT_NE(reserved_atlas_name(taken), "") << taken;
  for (const char* free : {"omega", "a", "y2", "pa1", "r_e"}) EXPECT_EQ(reserved_atlas_name(free), "") << free;
  for (const ModelInfo& m : model_catalog()) {  // so no built-in model's parameter or state collides
    for (const ParameterSpec& p : m.parameters) EXPECT_EQ(reserved_atlas_name(p.name), "") << m.name << "." << p.name;
    for (int c = 1; c <= m.dimension; ++c) EXPECT_EQ(reserved_atlas_name("y" + std::to_string(c)), "") << m.name;
  }
}

TEST(Jobs, OverridesReplaceCreateAndReportThemselves) {
  const Job j = parse_job(base, "job.toml", {"solver.method=dopri5", "parameters.b=2.5", "axes.0.linspace=[0, 2, 3]",
                                              "output.tile_size=7", "protocol.recorded_periods=1"});
  EXPECT_EQ(j.solver.method, "dopri5");
  EXPECT_DOUBLE_EQ(j.parameters[1], 2.5);
  EXPECT_EQ(j.axes[0].values[0], (std::vector<double>{0.0, 1.0, 2.0}));
  EXPECT_EQ(j.tile_size, 7);
  EXPECT_NE(j.hash, parse_job(base, "job.toml").hash);
  EXPECT_NE(error_of(base, {"solver.rtol=-1"}).find("--set solver.rtol=-1"), std::string::npos);
  EXPECT_NE(error_of(base, {"axes.5.name=\"a\""}).find("not an index"), std::string::npos);
  EXPECT_NE(error_of(base, {"noequals"}).find("key=value"), std::string::npos);
  // Every error about what an override made names the override and the job it was applied to
  // (bench applies the same overrides to several jobs), new tables and array elements included.
  EXPECT_NE(error_of(base, {"solver.rtol=-1"}).find("--set solver.rtol=-1 (on job.toml): solver.rtol"), std::string::npos);
  EXPECT_NE(error_of(base, {"nosuch.key=1"}).find("--set nosuch.key=1 (on job.toml): nosuch: unknown key"), std::string::npos);
  EXPECT_NE(error_of(base, {"axes.0.linspace=[0, \"x\", 3]"}).find("--set axes.0.linspace=[0, \"x\", 3] (on job.toml)"),
            std::string::npos);
}

TEST(Jobs, SameJobSameHashWhateverTheFormatting) {
  const std::string reformatted = replace(replace(base, "k = 0.1", "k=0.1   # damping"), "rtol = 1e-9", "rtol = 1.0e-9");
  EXPECT_EQ(parse_job(base, "a.toml").hash, parse_job(reformatted, "b.toml").hash);
}

TEST(ResolvedSettings, FillInDefaultsExactlyAndNameWhatDiffers) {
  const Job job = parse_job(base, "job.toml");
  const std::string mine = resolved_settings(job);
  // Defaults the job file does not mention are there, values read back exactly.
  EXPECT_NE(mine.find(" event_probes=1 "), std::string::npos) << mine;
  EXPECT_NE(mine.find(" rtol=1e-09 "), std::string::npos) << mine;
  EXPECT_NE(mine.find(" section_period=6 "), std::string::npos) << mine;
  Job other = job;
  other.solver.rtol = {std::nextafter(1e-9, 1.0)};
  other.solver.events.probes = 3;
  EXPECT_EQ(settings_difference(mine, mine), "");
  const std::string diff = settings_difference(resolved_settings(other), mine);
  const std::string head = "event_probes: atlas 3, this build 1; rtol: atlas ", tail = ", this build 1e-09";
  ASSERT_EQ(diff.rfind(head, 0), 0u) << diff;
  ASSERT_GT(diff.size(), head.size() + tail.size()) << diff;
  EXPECT_EQ(diff.substr(diff.size() - tail.size()), tail) << diff;
  // One ulp away from 1e-9 is told apart, and printed so that it reads back exactly.
  EXPECT_EQ(std::strtod(diff.substr(head.size(), diff.size() - head.size() - tail.size()).c_str(), nullptr),
            other.solver.rtol[0]) << diff;
  EXPECT_EQ(settings_difference("method=dopri5 max_steps=5", "method=dopri5"), "max_steps: atlas 5, this build (none)");
  EXPECT_EQ(settings_difference("method=dopri5", "method=dopri5 max_steps=5"), "max_steps: atlas (none), this build 5");
}

TEST(ResolvedSettings, NameTheEventsLeftOutAndTheStepFactorsPrecision) {
  // The valve's grazing protocol: "turn" (a pure detection) is neither its stopping event nor
  // recorded, so it is left out, and said so; event_counts records every event.
  const std::string valve = R"(model = "pressure_relief_valve"
[[axes]]
name = "y2"
linspace = [0.0, 1.0, 3]
[protocol]
t_end = 200.0
stop_event = "impact"
stop_count = 2
[output]
fields = ["status", "event_state"]
)";
  const Job job = parse_job(valve, "valve.toml");
  const std::string mine = resolved_settings(job);
  EXPECT_NE(mine.find(" unwatched_events=turn"), std::string::npos) << mine;
  EXPECT_NE(mine.find(" step_factor=single "), std::string::npos) << mine;
  for (const char* set : {"solver.watch_all_events=1", "output.fields=[\"status\", \"event_counts\"]"})
    EXPECT_EQ(resolved_settings(parse_job(valve, "valve.toml", {set})).find("unwatched_events"), std::string::npos) << set;
  const std::string exact = resolved_settings(parse_job(valve, "valve.toml", {"solver.double_precision_step_factor=1"}));
  EXPECT_EQ(exact.find("step_factor="), std::string::npos) << exact;  // the words of atlases before the choice
  EXPECT_EQ(settings_difference(exact, mine), "step_factor: atlas (none), this build single");
}

TEST(ScanSpace, TilesCoverEveryProblemOnce) {
  for (long long tile_size : {1LL, 4LL, 7LL, 15LL, 100LL}) {
    Job j = parse_job(base, "job.toml", {"output.tile_size=" + std::to_string(tile_size)});
    const ScanSpace s(j);
    EXPECT_EQ(s.problem_count(), 15);
    std::multiset<long long> seen;
    for (long long t = 0; t < s.tile_count(); ++t) {
      const auto p = s.tile_problems(t);
      EXPECT_LE(static_cast<long long>(p.size()), tile_size);
      seen.insert(p.begin(), p.end());
    }
    ASSERT_EQ(seen.size(), 15u) << tile_size;
    for (long long i = 0; i < 15; ++i) EXPECT_EQ(seen.count(i), 1u);
  }
}

TEST(ScanSpace, AxesAndEnsembleMapToParametersAndStates) {
  const Job j = parse_job(R"(model = "bouncing_ball"
[[axes]]
name = "r"
values = [0.1, 0.2]
[[axes]]
names = ["g", "y2"]
values = [[9.0, 1.0], [10.0, 2.0], [11.0, 3.0]]
[ensemble]
count = 4
seed = 7
[ensemble.ranges]
y1 = [1.0, 3.0]
[protocol]
t_end = 1
)", "zip.toml");
  const ScanSpace s(j);
  EXPECT_EQ(s.dims(), (std::vector<long long>{2, 3, 4}));
  EXPECT_EQ(s.dim_names(), (std::vector<std::string>{"r", "g+y2", "member"}));
  std::vector<long long> all(24);
  for (long long i = 0; i < 24; ++i) all[static_cast<std::size_t>(i)] = i;
  BatchRequest b;
  s.fill(all, b);
  for (long long i = 0; i < 24; ++i) {
    const long long member = i % 4, pair = (i / 4) % 3, r = i / 12;
    EXPECT_DOUBLE_EQ(b.params[24 + i], r == 0 ? 0.1 : 0.2);          // r
    EXPECT_DOUBLE_EQ(b.params[i], 9.0 + double(pair));               // g, zipped with y2
    EXPECT_DOUBLE_EQ(b.y0[24 + i], 1.0 + double(pair));              // y2
    const double y1 = b.y0[i];
    EXPECT_GE(y1, 1.0);
    EXPECT_LT(y1, 3.0);
    EXPECT_DOUBLE_EQ(y1, 1.0 + 2.0 * counter_uniform(7, static_cast<std::uint64_t>(i), 0));
    (void)member;
  }
  // A different subset gives the same values for the same problems (tiling independence).
  BatchRequest part;
  s.fill({5, 17}, part);
  EXPECT_EQ(part.y0[0], b.y0[5]);
  EXPECT_EQ(part.y0[1], b.y0[17]);
}

TEST(CounterRng, UniformAndIndependentOfOrder) {
  double sum = 0;
  for (std::uint64_t i = 0; i < 100000; ++i) {
    const double u = counter_uniform(42, i, 1);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / 100000, 0.5, 0.005);
  EXPECT_NE(counter_uniform(42, 1, 0), counter_uniform(43, 1, 0));
  EXPECT_NE(counter_uniform(42, 1, 0), counter_uniform(42, 1, 1));
  EXPECT_EQ(counter_uniform(42, 123, 2), counter_uniform(42, 123, 2));
}

}  // namespace
}  // namespace odeatlas

namespace odeatlas {
namespace {

TEST(GlobalPeriod, RationalRatiosAndTheirLcm) {
  EXPECT_EQ(global_period(4.0 / 3.0, "r"), 4.0);  // (omega_r1, omega_r2) = (4, 3): T = 4 (Sect. 5)
  EXPECT_EQ(global_period(1.0 / 3.0, "r"), 1.0);  // omega_2 = 3 omega_1: T = T1
  EXPECT_EQ(global_period(2.0, "r"), 2.0);
  EXPECT_EQ(global_period(0.3 / 0.7, "r"), 3.0);  // decimals that are exact rationals
  EXPECT_EQ(global_period(10.0 / 9.0, "r"), 10.0);
  EXPECT_EQ(exact_rational(0.75, "r").num, 3);
  EXPECT_EQ(exact_rational(0.75, "r").den, 4);
  EXPECT_THROW(global_period(std::sqrt(2.0), "r"), InputError);       // quasi-periodic forcing
  EXPECT_THROW(global_period(12345.0 / 7.0, "r"), InputError);        // a period beyond the maximum
  EXPECT_THROW(global_period(-1.0, "r"), InputError);
}

TEST(GlobalPeriod, JobsAcceptRatiosAndRejectIrrationalOnes) {
  const std::string km = R"(model = "keller_miksis"
[parameters]
omega_r1 = 4.0
omega_r2 = 3.0
[[axes]]
names = ["omega_r1", "omega_r2"]
values = [[4, 3], ["1/2", 1], [0.3, 0.7]]
[protocol]
section_period = "global"
transient_periods = 1
recorded_periods = 2
)";
  const Job j = parse_job(km, "km.toml");
  EXPECT_TRUE(j.global_section);
  const ScanSpace s(j);
  BatchRequest b;
  s.fill({0, 1, 2}, b);
  EXPECT_EQ(b.section_periods, (std::vector<double>{4.0, 1.0, 3.0}));
  const std::string irrational = replace(km, "[0.3, 0.7]", "[1.4142135623730951, 1.0]");
  EXPECT_NE(error_of(irrational).find("job.toml:5: axes[0]: the forcing period ratio = 1.4142135623730951 is not a rational"),
            std::string::npos) << error_of(irrational);
  const std::string duffing = "model = \"duffing\"\n[protocol]\nsection_period = \"global\"\nrecorded_periods = 2\n";
  EXPECT_NE(error_of(duffing).find("job.toml:3: protocol.section_period: model duffing has no global period"), std::string::npos);
  EXPECT_NE(error_of(replace(km, "omega_r2 = 3.0", "p_v = 2e5")).find("p_inf must exceed the vapour pressure"), std::string::npos);
}

}  // namespace
}  // namespace odeatlas

namespace odeatlas {
namespace {

TEST(ShippedJobs, TheCampaignJobsParseWithTheirSizes) {
  const std::string dir = ODEATLAS_SOURCE_DIR "/jobs/";
  const Job km = load_job(dir + "km_paper_campaign.toml");
  EXPECT_EQ(km.axes[0].size(), 61);  // 36 pairs of set (28) + 25 new pairs of set (29)
  EXPECT_TRUE(km.global_section);
  EXPECT_EQ(ScanSpace(km).problem_count(), 61LL * 501 * 501 * 10);
  EXPECT_EQ(km.protocol.transient_periods, 2048);
  EXPECT_EQ(km.protocol.recorded_periods, 8192);
  // The adaptive campaign: level 0 of 126 x 126, two levels of 2 to the paper's 501 x 501.
  const Job adaptive = load_job(dir + "km_paper_campaign_adaptive.toml");
  EXPECT_EQ(ScanSpace(adaptive).problem_count(), 61LL * 126 * 126 * 10);
  ASSERT_TRUE(adaptive.refine.present);
  EXPECT_EQ((adaptive.axes[1].size() - 1) * 4 + 1, 501);
  EXPECT_EQ(adaptive.refine.levels, 2);
  EXPECT_EQ(adaptive.refine.factor, 2);
  EXPECT_EQ(adaptive.refine.drivers.size(), 4u);
  EXPECT_GT(adaptive.protocol.early_stop.window, 0);  // early stop on
  EXPECT_EQ(adaptive.protocol.transient_periods, 2048);
  for (int k : {1, 2, 5}) {
    const Job prv = load_job(dir + "prv_grazing_k" + std::to_string(k) + ".toml");
    EXPECT_EQ(ScanSpace(prv).problem_count(), 1024LL * 1024);
    EXPECT_EQ(prv.protocol.stop_count, k + 1);
  }
}

}  // namespace
}  // namespace odeatlas

namespace odeatlas {
namespace {

// A scan keeps only the outputs its fields need; the backends then leave the others unallocated.
TEST(BatchRequest, KeepsOnlyWhatTheFieldsNeed) {
  const BatchRequest plain = batch_request(parse_job(base, "job.toml", {}));
  EXPECT_FALSE(plain.outputs.has(Output::final_state));
  EXPECT_FALSE(plain.outputs.has(Output::rejected));
  EXPECT_FALSE(plain.outputs.has(Output::event_counts));
  EXPECT_TRUE(plain.outputs.has(Output::sections));
  const BatchRequest full = batch_request(
      parse_job(base, "job.toml", {R"(output.fields=["status", "y_end", "rejected_steps"])"}));
  EXPECT_TRUE(full.outputs.has(Output::final_state));
  EXPECT_TRUE(full.outputs.has(Output::rejected));
  EXPECT_FALSE(full.outputs.has(Output::event_counts));
  EXPECT_FALSE(full.outputs.has(Output::sections));

  // Through a backend: what was not asked for stays empty, what was is there for every problem.
  const Job job = parse_job(base, "job.toml", {R"(output.fields=["status", "t_end"])"});
  const ScanSpace space(job);
  BatchRequest rq = batch_request(job);
  space.fill(space.tile_problems(0), rq);
  BatchResult r;
  make_cpu_backend(1)->run(rq, r);
  EXPECT_EQ(r.get<Output::final_time>().size(), static_cast<std::size_t>(rq.count));
  EXPECT_TRUE(r.get<Output::final_state>().empty());  // t_end needs the final time alone
  EXPECT_TRUE(r.get<Output::rejected>().empty());
  EXPECT_EQ(r.get<Output::status>().size(), static_cast<std::size_t>(rq.count));
}


TEST(ScanSpace, ARefinedLevelsPointsCarryTheOtherAxesAndMembers) {
  // Axes: y2 and y1 refined, g carried along; a level of scale 4 with two points.
  const Job j = parse_job(R"(model = "bouncing_ball"
[[axes]]
name = "y2"
linspace = [0.0, 1.0, 3]
[[axes]]
name = "g"
values = [9.0, 10.0]
[[axes]]
name = "y1"
logspace = [0.0, 2.0, 3]
[ensemble]
count = 2
seed = 3
[protocol]
t_end = 1
[refine]
axes = ["y1", "y2"]
levels = 2
[[refine.fields]]
field = "status"
)", "level.toml");
  ASSERT_TRUE(j.refine.present);
  EXPECT_EQ(j.refine.axis_a, 0);  // in the job's order: y2 first
  EXPECT_EQ(j.refine.axis_b, 2);
  LevelPlane plane;
  plane.level = 2;
  plane.axis_a = 0;
  plane.axis_b = 2;
  plane.scale = 4;
  plane.points = {{1, 6}, {7, 0}};
  const ScanSpace s(j, plane);
  EXPECT_EQ(s.dims(), (std::vector<long long>{2, 2, 2}));
  EXPECT_EQ(s.dim_names(), (std::vector<std::string>{"g", "point", "member"}));
  std::vector<long long> all(8);
  for (long long i = 0; i < 8; ++i) all[static_cast<std::size_t>(i)] = i;
  BatchRequest b;
  s.fill(all, b);
  for (long long i = 0; i < 8; ++i) {
    const long long point = (i / 2) % 2, g = i / 4;
    // y2 (component 1) on its linspace of the level's 9-point lattice, bit for bit.
    EXPECT_EQ(b.y0[8 + i], point == 0 ? 0.0 + (1.0 - 0.0) * 1.0 / 8.0 : 0.0 + (1.0 - 0.0) * 7.0 / 8.0) << i;
    // y1 (component 0) logarithmically between its values 1, 10, 100: lattice index 6 of 9 is
    // 10^1.5; index 0 is 1.
    EXPECT_NEAR(b.y0[i], point == 0 ? std::pow(10.0, 1.5) : 1.0, 1e-12) << i;
    const std::size_t g_index = static_cast<std::size_t>(find_model("bouncing_ball").parameter_index("g"));
    EXPECT_EQ(b.params[g_index * 8 + static_cast<std::size_t>(i)], g == 0 ? 9.0 : 10.0);
  }
  EXPECT_EQ(lattice_value(j.axes[0], 0, 4, 4), 0.5);
  EXPECT_EQ(lattice_value(j.axes[2], 0, 8, 4), 100.0);
  std::set<long long> tiles_seen;
  for (long long t = 0; t < s.tile_count(); ++t)
    for (long long p : s.tile_problems(t)) EXPECT_TRUE(tiles_seen.insert(p).second);
  EXPECT_EQ(tiles_seen.size(), 8u);
}

}  // namespace
}  // namespace odeatlas

// Command-line value parsing and solver settings: precise errors for bad input.
#include <CLI/CLI.hpp>
#include <gtest/gtest.h>

#include <functional>

#include "src/cli/bench_command.hpp"
#include "src/model_catalog.hpp"
#include "src/solver_keys.hpp"
#include "src/util/errors.hpp"
#include "src/util/parse.hpp"

namespace odeatlas {
namespace {

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Parse, NumbersAndLists) {
  EXPECT_DOUBLE_EQ(parse_finite("1e-3", "x"), 1e-3);
  EXPECT_EQ(parse_list("1,2.5,-3", "y0"), (std::vector<double>{1, 2.5, -3}));
  EXPECT_NE(message_of([] { parse_finite("abc", "--t-end"); }).find("--t-end"), std::string::npos);
  EXPECT_NE(message_of([] { parse_finite("inf", "x"); }).find("finite"), std::string::npos);
  EXPECT_NE(message_of([] { parse_finite("nan", "x"); }).find("finite"), std::string::npos);
  EXPECT_NE(message_of([] { parse_list("1,,2", "--y0"); }).find("value 2"), std::string::npos);
  EXPECT_NE(message_of([] { parse_count("0", "--max-events"); }).find("positive"), std::string::npos);
  EXPECT_NE(message_of([] { split_assignment("omega", "--set"); }).find("name=value"), std::string::npos);
}

TEST(Catalog, ModelsParametersEvents) {
  const ModelInfo& ball = find_model("bouncing_ball");
  EXPECT_EQ(ball.dimension, 2);
  EXPECT_EQ(ball.parameter_index("r"), 1);
  EXPECT_EQ(ball.event_index("impact"), 0);
  EXPECT_NE(message_of([] { find_model("lorentz"); }).find("lorenz"), std::string::npos);  // lists known
  EXPECT_NE(message_of([&] { ball.parameter_index("mass"); }).find("mass"), std::string::npos);
  EXPECT_EQ(find_model("duffing").parameters.size(), 4u);
  EXPECT_EQ(model_catalog().size(), 6u);
  const ModelInfo& prv = find_model("pressure_relief_valve");
  EXPECT_NO_THROW(prv.check_parameter(prv.parameter_index("r"), 1.0));
  EXPECT_NE(message_of([&] { prv.check_parameter(prv.parameter_index("r"), 1.01); }).find("r = 1.01 is outside the physical range [0, 1]"), std::string::npos);
  EXPECT_NE(message_of([&] { prv.check_parameter(prv.parameter_index("q"), -0.1); }).find("q = -0.1"), std::string::npos);
  EXPECT_NE(message_of([&] { prv.check_parameter(prv.parameter_index("beta"), 0.0); }).find("(0, inf]"), std::string::npos);
}

TEST(SolverKeys, SetAndReject) {
  SolverOptions o;
  set_solver_key(o, "safety", 0.8);
  set_solver_key(o, "event_probes", 5);
  set_solver_key(o, "max_steps", 1000);
  EXPECT_DOUBLE_EQ(o.control.safety, 0.8);
  EXPECT_EQ(o.events.probes, 5);
  EXPECT_EQ(o.max_steps, 1000);
  EXPECT_NE(message_of([&] { set_solver_key(o, "safety", 1.5); }).find("safety"), std::string::npos);
  EXPECT_NE(message_of([&] { set_solver_key(o, "min_step", -1); }).find("min_step"), std::string::npos);
  EXPECT_NE(message_of([&] { set_solver_key(o, "event_probes", 2.5); }).find("integer"), std::string::npos);
  EXPECT_NE(message_of([&] { set_solver_key(o, "saftey", 0.9); }).find("unknown"), std::string::npos);
}

TEST(SolverKeys, ValidateTolerances) {
  SolverOptions o;
  o.rtol = {-1e-8};
  EXPECT_NE(message_of([&] { validate_solver_options(o, 2); }).find("rtol"), std::string::npos);
  o.rtol = {1e-8, 1e-8, 1e-8};
  EXPECT_NE(message_of([&] { validate_solver_options(o, 2); }).find("1 or 2"), std::string::npos);
  o.rtol = {0};
  o.atol = {0};
  EXPECT_NE(message_of([&] { validate_solver_options(o, 2); }).find("both 0"), std::string::npos);
  o.rtol = {1e-8, 1e-6};
  o.atol = {1e-10};
  EXPECT_NO_THROW(validate_solver_options(o, 2));
}

/// The arguments of `odeatlas bench job.toml OPTIONS` as the command line parses them.
BenchArguments bench_arguments(const std::string& options) {
  CLI::App app;
  BenchArguments a;
  add_bench_command(app, a);
  app.parse("bench job.toml " + options, false);
  return a;
}

TEST(BenchOptions, Fp64CountersOnlyWhenAskedFor) {
  // Counting slows a GPU kernel down many times over: off unless --counters asks; --no-counters,
  // which scripts gave before it was the default, is still accepted; the last one given counts.
  EXPECT_FALSE(bench_arguments("").counters);
  EXPECT_TRUE(bench_arguments("--counters").counters);
  EXPECT_FALSE(bench_arguments("--no-counters").counters);
  EXPECT_FALSE(bench_arguments("--counters --no-counters").counters);
  EXPECT_TRUE(bench_arguments("--no-counters --counters").counters);
}

}  // namespace
}  // namespace odeatlas

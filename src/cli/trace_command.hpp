// `odeatlas trace`: one trajectory, printed as CSV rows of events, section samples and steps.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace odeatlas {

/// The command line of `odeatlas trace`, as given (checked by run_trace).
struct TraceArguments {
  std::string model;
  std::string model_file;  ///< a model header compiled at run time
  std::string y0;
  std::vector<std::string> sets;
  std::vector<std::string> solver_settings;
  std::optional<double> t_end;
  std::string method = "rkck45";
  std::string rtol = "1e-8";
  std::string atol = "1e-8";
  std::optional<double> dt;
  std::vector<std::string> max_events;
  std::optional<double> section_period;
  long long transient = 0;
  std::optional<long long> samples;
  bool steps = false;
  std::string backend = "cpu";
  long long max_rows = 1000000;
};

/// Declares the `trace` subcommand's options on `app`, bound to `args`.
CLI::App* add_trace_command(CLI::App& app, TraceArguments& args);

/// Runs the trace and writes CSV to `out`, the final status to `err`; returns the exit code.
/// Throws InputError for bad input.
int run_trace(const TraceArguments& args, std::ostream& out, std::ostream& err);

}  // namespace odeatlas

// The odeatlas command line: subcommands, and the one place where errors become exit codes.
#include <CLI/CLI.hpp>
#include <hdf5.h>
#include <spdlog/spdlog.h>

#include <iostream>

#include "src/cli/bench_command.hpp"
#include "src/cli/grazing_command.hpp"
#include "src/cli/fields_command.hpp"
#include "src/cli/models_command.hpp"
#include "src/cli/render_command.hpp"
#include "src/cli/status_command.hpp"
#include "src/cli/trace_command.hpp"
#include "src/cli/upgrade_command.hpp"
#include "src/run/run_command.hpp"
#include "src/util/build_info.hpp"
#include "src/util/errors.hpp"
#include "src/util/logging.hpp"

int main(int argc, char** argv) {
  using namespace odeatlas;
  // Every HDF5 object is closed by its owner; a close that failed (a full disk) must not be
  // retried by HDF5's exit handler, which then crashes. Before any other HDF5 call.
  H5dont_atexit();
  CLI::App app{"odeatlas: brute-force maps of nonlinear ODE dynamics on CPUs and GPUs"};
  app.require_subcommand(1);
  app.fallthrough();  // --log-level may follow the subcommand
  app.set_version_flag("--version", build_description());
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off");
  CLI::App* models = app.add_subcommand("models", "list the models, their parameters and events");
  ModelsArguments models_args;
  models->add_option("--model-file", models_args.model_file, "a model header (docs/models.md): describe its model (compiled at run time)");
  models->add_option("--job", models_args.job, "a job file: describe its model");
  models->add_flag("--source", models_args.source, "print the model's source (with --job or --model-file)");
  models->add_option("--cuda-arch", models_args.cuda_arch,
                     "compile the model's CUDA kernels for sm_N with NVRTC (no GPU needed) and report their registers and spills")
      ->check(CLI::Range(50, 200));
  models->add_option("--set", models_args.sets, "KEY=VALUE override of the job, as for run (repeatable; with --job)");
  CLI::App* fields = app.add_subcommand("fields", "list the fields a job may record (output.fields)");
  bool fields_markdown = false;
  fields->add_flag("--markdown", fields_markdown, "as the Markdown table of docs/jobs.md");
  TraceArguments trace_args;
  CLI::App* trace = add_trace_command(app, trace_args);
  RunArguments run_args;
  CLI::App* run = add_run_command(app, run_args);
  RenderArguments render_args;
  CLI::App* render_cmd = add_render_command(app, render_args);
  BenchArguments bench_args;
  CLI::App* bench = add_bench_command(app, bench_args);
  GrazingArguments grazing_args;
  CLI::App* grazing = add_grazing_command(app, grazing_args);
  UpgradeArguments upgrade_args;
  CLI::App* upgrade_cmd = add_upgrade_command(app, upgrade_args);
  std::string status_path;
  CLI::App* status = app.add_subcommand("status", "progress and status counts of an atlas");
  status->add_option("atlas", status_path, "atlas file")->required();
  bool status_per_rank = false;
  status->add_flag("--ranks", status_per_rank, "a line per rank: tiles, problems and tile compute time (load balance)");
  bool status_verify = false;
  status->add_flag("--verify", status_verify, "read every done tile's status values and check them against its counts (reads /status)");
  // The first word that is no option names the command: say so when it names none.
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--log-level") {
      ++i;
      continue;
    }
    if (word.rfind('-', 0) == 0) continue;
    std::string known;
    bool found = false;
    for (const CLI::App* s : app.get_subcommands([](CLI::App*) { return true; })) {
      known += (known.empty() ? "" : ", ") + s->get_name();
      found = found || s->get_name() == word;
    }
    if (!found) {
      std::cerr << "odeatlas: error: '" << word << "' is not a command (" << known << "); see odeatlas --help\n";
      return 2;
    }
    break;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "odeatlas: error: " << e.what() << "\n";
    return 2;
  }
  if (run->parsed()) return run_scan(run_args, log_level);  // owns MPI and its own error handling
  try {
    init_logging(launcher_rank(), log_level);
    if (models->parsed()) {
      print_models(std::cout, models_args);
      return 0;
    }
    if (fields->parsed()) {
      print_fields(std::cout, fields_markdown);
      return 0;
    }
    if (trace->parsed()) return run_trace(trace_args, std::cout, std::cerr);
    if (render_cmd->parsed()) {
      render(render_args);
      return 0;
    }
    if (bench->parsed()) return run_bench(bench_args);
    if (grazing->parsed()) {
      extract_grazing_lines(grazing_args);
      return 0;
    }
    if (upgrade_cmd->parsed()) return upgrade(upgrade_args);
    if (status->parsed()) {
      print_status(status_path, std::cout, status_per_rank, status_verify);
      return 0;
    }
  } catch (const InputError& e) {
    std::cerr << "odeatlas: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "odeatlas: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

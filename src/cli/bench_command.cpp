// `odeatlas bench` (see bench_command.hpp).
#include "src/cli/bench_command.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>

#include "src/backends/backend.hpp"
#include "src/job/job_parser.hpp"
#include "src/scan/batch_request.hpp"
#include "src/scan/scan_space.hpp"
#include "src/util/clock.hpp"
#include "src/util/errors.hpp"

namespace odeatlas {

CLI::App* add_bench_command(CLI::App& app, BenchArguments& a) {
  CLI::App* c = app.add_subcommand("bench", "run benchmark jobs (jobs/bench/*.toml) and print one table of rates");
  c->add_option("jobs", a.jobs, "job files")->required();
  c->add_option("--set", a.sets, "KEY=VALUE override applied to every job (repeatable)");
  c->add_option("--backend", a.backend, "auto, cpu, cuda")->check(CLI::IsMember({"auto", "cpu", "cuda"}));
  c->add_option("--check", a.check, "problems re-run on the CPU backend and compared (default 64; 0: none)")
      ->check(CLI::Range(0LL, 1000000000LL));
  c->add_flag("!--no-end-to-end", a.end_to_end, "skip timing `odeatlas run` with the atlas written");
  c->add_flag("--counters,!--no-counters", a.counters,
              "read the GPU's FP64 hardware counters for the FP64 columns (off by default: a counted kernel runs "
              "far slower, 9 ms became 0.586 s on an H100; --no-counters keeps them off, as under Nsight Compute)");
  c->add_option("--gpus", a.gpus, "devices a projection ([bench] projects) also divides the time over (default 8)")
      ->check(CLI::Range(1, 1000000));
  return c;
}

namespace {

/// A table cell with one decimal, "-" for NaN (not measured).
std::string one_decimal(double value) { return std::isnan(value) ? "-" : fmt::format("{:.1f}", value); }

/// `odeatlas run JOB --out TMP --backend B` as a child process (its own MPI), timed; NaN on failure.
double time_run(const std::string& job, const std::vector<std::string>& sets, const std::string& backend) {
  const std::string out = (std::filesystem::temp_directory_path() / fmt::format("odeatlas-bench-{}.h5", getpid())).string();
  std::vector<std::string> args = {"/proc/self/exe", "run", job, "--out", out, "--backend", backend, "--restart",
                                   "--progress-interval", "0", "--log-level", "warn"};
  for (const std::string& s : sets) args.insert(args.end(), {"--set", s});
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) return NAN;
  if (pid == 0) {
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return NAN;
  const double s = seconds_since(start);
  std::remove(out.c_str());
  std::remove((out + ".runlog").c_str());
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? s : NAN;
}

/// How a backend's results compare with the CPU's on a sample of problems. Problems whose CPU
/// result itself moves by more than the threshold when the tolerances are divided by 10 are
/// sensitive (chaotic orbits: any change in rounding separates them): only their statuses are
/// compared; `worst` is the largest relative difference over the others.
struct Comparison {
  long long status_mismatches = 0;
  long long sensitive = 0;
  double worst = 0;
};

constexpr double check_threshold = 1e-5;

/// Per problem (m of them, rows of m values each), the largest relative difference of a and b.
void compare(const std::vector<double>& a, const std::vector<double>& b, long long m, std::vector<double>& worst) {
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    double& w = worst[i % static_cast<std::size_t>(m)];
    if (std::isnan(a[i]) && std::isnan(b[i])) continue;
    if (std::isnan(a[i]) || std::isnan(b[i])) w = HUGE_VAL;  // a value on one backend only
    else w = std::fmax(w, std::fabs(a[i] - b[i]) / std::fmax(1.0, std::fabs(a[i])));
  }
}

/// Per-problem differences of two results of the same m problems over the outputs both recorded.
std::vector<double> differences(const BatchResult& a, const BatchResult& b, long long m) {
  std::vector<double> worst(static_cast<std::size_t>(m), 0.0);
  compare(a.get<Output::final_state>(), b.get<Output::final_state>(), m, worst);
  compare(a.get<Output::maxima>(), b.get<Output::maxima>(), m, worst);
  compare(a.get<Output::event_state>(), b.get<Output::event_state>(), m, worst);
  return worst;
}

Comparison check_against_cpu(const BatchRequest& full, const BatchResult& result, long long samples) {
  // Problems spread evenly over the batch, run again on the CPU, and once more at tolerances / 10.
  BatchRequest rq = full;
  const long long n = full.count, m = std::min(samples, n);
  std::vector<long long> pick(static_cast<std::size_t>(m));
  for (long long k = 0; k < m; ++k) pick[static_cast<std::size_t>(k)] = k * n / m;
  auto gather = [&](const std::vector<double>& rows, long long per_problem_rows) {
    std::vector<double> out(static_cast<std::size_t>(per_problem_rows * m));
    for (long long r = 0; r < per_problem_rows; ++r)
      for (long long k = 0; k < m; ++k)
        out[static_cast<std::size_t>(r * m + k)] = rows[static_cast<std::size_t>(r * n + pick[static_cast<std::size_t>(k)])];
    return out;
  };
  const long long dims = static_cast<long long>(full.y0.size()) / std::max(1LL, n);
  const long long params = static_cast<long long>(full.params.size()) / std::max(1LL, n);
  rq.count = m;
  rq.y0 = gather(full.y0, dims);
  rq.params = gather(full.params, params);
  if (!full.section_periods.empty()) rq.section_periods = gather(full.section_periods, 1);
  BatchResult cpu, tight, picked;
  make_cpu_backend()->run(rq, cpu);
  BatchRequest tighter = rq;
  for (double& t : tighter.solver.rtol) t /= 10;
  for (double& t : tighter.solver.atol) t /= 10;
  make_cpu_backend()->run(tighter, tight);
  const long long d = result.dimension;
  picked.get<Output::final_state>() = gather(result.get<Output::final_state>(), d);
  if (!result.get<Output::maxima>().empty())  // the system's rows alone
    picked.get<Output::maxima>() = gather(result.get<Output::maxima>(), static_cast<long long>(result.size(Output::maxima)) / n);
  if (!result.get<Output::event_state>().empty()) picked.get<Output::event_state>() = gather(result.get<Output::event_state>(), d);
  const std::vector<double> against_cpu = differences(cpu, picked, m), against_tight = differences(cpu, tight, m);
  Comparison c;
  for (long long k = 0; k < m; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    if (cpu.get<Output::status>()[i] != result.get<Output::status>()[static_cast<std::size_t>(pick[i])]) ++c.status_mismatches;
    if (against_tight[i] > check_threshold) ++c.sensitive;
    else c.worst = std::fmax(c.worst, against_cpu[i]);
  }
  return c;
}

/// The work of a job: the forcing periods all its problems integrate with a section protocol,
/// else its problems (what a rate of the workload that samples it is measured in).
struct Work {
  double amount;
  bool periods;
  const char* unit() const { return periods ? "forcing periods" : "problems"; }
};

Work work_of(const Job& job, const ScanSpace& space) {
  if (!(job.protocol.section_period > 0)) return {static_cast<double>(space.problem_count()), false};
  const double per_problem = static_cast<double>(job.protocol.transient_periods + job.protocol.recorded_periods);
  return {per_problem * space.section_period_sum(), true};
}

/// `[bench] projects`: the full job's time at the rates its sample ran at, on one device and on
/// `gpus` (linear scaling: tiles are independent).
std::string projection(const std::string& sample_name, const Job& sample_job, const Job& full, const Work& sample,
                       double kernel_s, double run_s, int gpus) {
  const ScanSpace space(full);
  const Work w = work_of(full, space);
  std::string out = fmt::format("projection of {} from {}: {} problems, {:.3e} {}\n", full.source, sample_name,
                                space.problem_count(), w.amount, w.unit());
  if (w.periods != sample.periods)
    return out + fmt::format("  not projected: the sample's work is counted in {}, the full job's in {}\n", sample.unit(), w.unit());
  auto line = [&](const char* what, double seconds) {
    const double rate = sample.amount / seconds, hours = w.amount / rate / 3600;
    out += fmt::format("  at the {} rate ({:.3e} {}/s): {:.1f} h on this device, {:.1f} h on {} (linear scaling)\n", what,
                       rate, w.unit(), hours, hours / gpus, gpus);
  };
  line("kernel", kernel_s);
  if (!std::isnan(run_s)) line("end-to-end (run s)", run_s);
  const Protocol &mine = sample_job.protocol, &theirs = full.protocol;
  const bool sample_stops_early = mine.early_stop.window > 0;
  if (theirs.early_stop.window > 0 && !sample_stops_early)
    out += "  the full job ends transients early (protocol.early_stop) and its sample does not measure that: the fixed "
           "protocol's time, an upper bound\n";
  if (sample_stops_early) {
    // The saving depends on the transient's length and on the mix of problems: a sample that
    // stops early projects only at the full job's own periods.
    if (mine.transient_periods == theirs.transient_periods && mine.recorded_periods == theirs.recorded_periods)
      out += "  the sample ends transients early (protocol.early_stop) at the full job's periods: the full job's time "
             "with early stop, at the sample's mix of problems (one batch: one tail of its slowest problems; the full "
             "job's tiles have one each)\n";
    else
      out += fmt::format("  the sample ends transients early at {} + {} periods, the full job has {} + {}: the saving "
                         "does not scale, the projection is not the full job's time\n",
                         mine.transient_periods, mine.recorded_periods, theirs.transient_periods, theirs.recorded_periods);
  }
  return out;
}

}  // namespace

int run_bench(const BenchArguments& a) {
  // Every job file, and the full job each sample projects, is read before anything runs: a bad
  // third file is reported at once, not after the first two workloads' minutes.
  struct Workload {
    std::string path;
    Job job, full;
  };
  std::vector<Workload> workloads;
  for (const std::string& path : a.jobs) {
    Workload w{path, load_job(path, a.sets), Job{}};
    if (!w.job.projects.empty()) w.full = load_job(w.job.projects, {});
    workloads.push_back(std::move(w));
  }
  auto backend = make_backend(a.backend);
  const bool count_fp64 = a.counters && backend->name() != "cpu";
  {  // a first tiny batch: GPU context creation (and the profiler's) is not part of any workload's time
    BatchRequest warm;
    warm.model = "harmonic";
    warm.count = 1;
    warm.params = {1.0};
    warm.y0 = {1.0, 0.0};
    warm.count_fp64 = count_fp64;
    BatchResult r;
    backend->run(warm, r);
  }
  fmt::print("backend: {}\n\n", backend->name());
  fmt::print("{:<34} {:>9} {:>12} {:>12} {:>9} {:>9} {:>9} {:>10} {:>12} {:>10} {:>7} {:>7} {:>16}\n", "workload",
             "problems", "accepted", "rhs evals", "kernel s", "batch s", "run s", "steps/s", "prob-per/s", "FP64 GF/s",
             "% peak", "pipe %", "vs CPU");
  std::set<std::string> reported;  // why the counters were unavailable, each reason told once
  std::string projections;
  int rc = 0;
  for (const Workload& w : workloads) {
    const std::string& path = w.path;
    const Job& job = w.job;
    const ScanSpace space(job);
    std::vector<long long> problems(static_cast<std::size_t>(space.problem_count()));
    for (std::size_t i = 0; i < problems.size(); ++i) problems[i] = static_cast<long long>(i);
    BatchRequest rq = batch_request(job);
    rq.outputs.add(Output::final_time).add(Output::final_state);  // the CPU check compares final states
    space.fill(problems, rq);
    rq.count_fp64 = count_fp64;
    BatchResult r;
    const auto start = std::chrono::steady_clock::now();
    backend->run(rq, r);
    const double batch = seconds_since(start);
    if (count_fp64 && !r.fp64_unavailable.empty() && reported.insert(r.fp64_unavailable).second)
      spdlog::warn("no FP64 counts: {}", r.fp64_unavailable);
    const double fp64_flops = r.fp64_operations / r.kernel_seconds;
    long long accepted = 0, rhs = 0;
    for (std::size_t i = 0; i < r.get<Output::accepted>().size(); ++i) {
      accepted += r.get<Output::accepted>()[i];
      rhs += r.get<Output::rhs_evaluations>()[i];
    }
    const Work work = work_of(job, space);
    const double periods = work.periods ? work.amount : 0;
    std::string check = "-";
    if (a.check > 0 && backend->name() != "cpu") {
      const Comparison c = check_against_cpu(rq, r, a.check);
      check = c.status_mismatches ? fmt::format("{} status!", c.status_mismatches) : fmt::format("{:.1e}", c.worst);
      if (c.sensitive) check += fmt::format(" ({} chaotic)", c.sensitive);
      if (c.status_mismatches || c.worst > check_threshold) rc = 1;  // chaotic samples: statuses only
    }
    const double run = a.end_to_end ? time_run(path, a.sets, backend->name()) : NAN;
    if (a.end_to_end && std::isnan(run)) rc = 1;
    fmt::print("{:<34} {:>9} {:>12} {:>12} {:>9.4g} {:>9.4g} {:>9} {:>10.3e} {:>12} {:>10} {:>7} {:>7} {:>16}\n",
               std::filesystem::path(path).stem().string(), rq.count, accepted, rhs, r.kernel_seconds, batch,
               std::isnan(run) ? std::string(a.end_to_end ? "failed" : "-") : fmt::format("{:.4g}", run),
               static_cast<double>(accepted) / r.kernel_seconds, periods > 0 ? fmt::format("{:.3e}", periods / r.kernel_seconds) : "-",
               one_decimal(fp64_flops / 1e9), one_decimal(100 * fp64_flops / r.fp64_peak_flops),
               one_decimal(r.fp64_pipe_utilisation), check);
    std::fflush(stdout);
    if (!job.projects.empty())
      projections += projection(std::filesystem::path(path).stem().string(), job, w.full, work, r.kernel_seconds, run, a.gpus);
  }
  fmt::print("\nkernel s: the integration (GPU: the kernel, transfers excluded); batch s: with transfers;\n"
             "run s: `odeatlas run` with the atlas written (whole process); prob-per/s: forcing periods per\n"
             "second of kernel time; FP64 GF/s: FP64 operations (2 x FMA + add + mul, GPU hardware counters of\n"
             "the timed kernel) per second of kernel time; % peak: of the GPU's FP64 peak (multiprocessors x FP64\n"
             "lanes x 2 x peak clock); pipe %: FP64 pipe busy while the SMs were active (only when it fits in the\n"
             "counters' one pass); \"-\": not counted (the counters are read only with --counters, on a GPU,\n"
             "where available); vs CPU: worst relative difference on a sample re-run on the CPU, over the problems\n"
             "whose CPU result moves by less than 1e-5 at tolerances / 10 (the others, chaotic, compare statuses\n"
             "only).\n");
  if (!projections.empty()) fmt::print("\n{}", projections);
  return rc;
}

}  // namespace odeatlas

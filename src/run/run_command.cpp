// `odeatlas run`: job -> scan space -> tiles handed out over MPI ranks -> backend -> atlas.
#include "src/run/run_command.hpp"

#include <CLI/CLI.hpp>
#include <mpi.h>
#include <omp.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "src/atlas/atlas.hpp"
#include "src/atlas/atlas_budget.hpp"
#include "src/atlas/atlas_check.hpp"
#include "src/atlas/atlas_journal.hpp"
#include "src/atlas/atlas_lock.hpp"
#include "src/atlas/rank_load.hpp"
#include "src/atlas/run_log.hpp"
#include "src/backends/backend.hpp"
#include "src/job/job_difference.hpp"
#include "src/job/job_parser.hpp"
#include "src/job/resolved_settings.hpp"
#include "src/model_catalog.hpp"
#include "src/run/level_runs.hpp"
#include "src/run/mpi_start.hpp"
#include "src/run/ranks.hpp"
#include "src/run/signals.hpp"
#include "src/run/tile_runs.hpp"
#include "src/scan/batch_request.hpp"
#include "src/scan/scan_space.hpp"
#include "src/util/build_info.hpp"
#include "src/util/clock.hpp"
#include "src/util/disk_space.hpp"
#include "src/util/errors.hpp"
#include "src/util/host_name.hpp"
#include "src/util/logging.hpp"
#include "src/util/output_path.hpp"
#include "src/util/parse.hpp"

namespace odeatlas {

CLI::App* add_run_command(CLI::App& app, RunArguments& a) {
  CLI::App* c = app.add_subcommand("run", "run a scan job into an atlas (resumes an unfinished atlas of the same job)");
  c->add_option("job", a.job, "job file (TOML, see docs/jobs.md)")->required();
  c->add_option("--out", a.out, "atlas file (HDF5)")->required();
  c->add_option("--set", a.sets, "override a job key: --set solver.rtol=1e-9 (repeatable)");
  c->add_option("--backend", a.backend, "auto | cpu | cuda (auto: a GPU per rank when the machine has GPUs, else the CPU)")
      ->check(CLI::IsMember({"auto", "cpu", "cuda"}));
  c->add_flag("--restart", a.restart, "start over: replace an atlas of a different (or the same) job (never one another run is writing)");
  c->add_option("--max-atlas-size", a.max_atlas_size, "refuse a job whose new atlas would be larger: 500G, 2T, 750GiB (default: the free space)")
      ->check([](const std::string& text) -> std::string {
        try {
          parse_size(text, "--max-atlas-size");
        } catch (const InputError&) {
          return "expected a size such as 500G, 2T or 750GiB, got '" + text + "'";
        }
        return "";
      });
  c->add_option("--progress-interval", a.progress_seconds, "seconds between progress lines (0: none)")
      ->check([](const std::string& text) -> std::string {
        try {
          if (parse_finite(text, "--progress-interval") >= 0) return "";
        } catch (const InputError&) {
        }
        return "expected seconds >= 0, got '" + text + "'";
      });
  c->add_option("--workers", a.workers,
                "tiles computed at once per rank, each by its own thread and backend (default 0: two on a GPU, one on the CPU)")
      ->check(CLI::Range(0, 16));
  c->add_option("--kernel-tiles", a.kernel_tiles,
                "on a GPU: tiles one kernel holds at once, taking each next tile's problems while the last tiles' slowest "
                "ones finish, for scans of long problems such as early-stop campaigns (default " + std::to_string(default_kernel_tiles) +
                    ": one kernel a tile, two workers)")
      ->check(CLI::Range(0, 256));
  return c;
}

namespace {

/// Decided by rank 0 and shared: what to do with the atlas path.
enum class AtlasAction : int { create = 0, resume = 1, refuse = 2 };

/// Whether the launcher gave this rank a GPU of its own: srun with --gpus-per-task=1 (or
/// --gpu-bind) leaves each task one entry in CUDA_VISIBLE_DEVICES.
bool gpu_bound_per_task(int gpus) {
  const char* visible = std::getenv("CUDA_VISIBLE_DEVICES");
  return gpus == 1 && visible && std::getenv("SLURM_LOCALID") && std::string(visible).find(',') == std::string::npos;
}

/// The backends of one rank, one per worker: a GPU per rank by node-local rank (or the one GPU
/// the launcher bound to the task), or the CPU with this rank's share of the node's cores
/// split among its workers.
/// --kernel-tiles, its default filled in.
int resolved_kernel_tiles(const RunArguments& a) { return a.kernel_tiles < 0 ? default_kernel_tiles : a.kernel_tiles; }

std::vector<std::unique_ptr<Backend>> choose_backends(const std::string& wanted, int workers, int kernel_tiles, const Ranks& r) {
  std::vector<std::unique_ptr<Backend>> out;
  const int gpus = cuda_device_count();
  if (wanted == "cuda") require_cuda();
  if (wanted == "cuda" || (wanted == "auto" && gpus > 0)) {
    // Two tiles in flight per GPU by default: one tile's slowest problems overlap the next
    // tile's start, transfers and writing (docs/performance.md: within 5 % of the kernel time);
    // with --kernel-tiles, one worker whose kernel holds the tiles.
    if (workers == 0) workers = kernel_tiles > 0 ? 1 : 2;
    int device = r.local_rank;
    if (gpu_bound_per_task(gpus)) device = 0;
    else if (r.local_size > gpus)
      throw InputError(std::to_string(r.local_size) + " ranks on this node but " + std::to_string(gpus) +
                       " GPU(s) visible: start one rank per GPU, or choose --backend cpu");
    for (int w = 0; w < workers; ++w) out.push_back(make_cuda_backend(device, kernel_tiles));
    return out;
  }
  const int cores = std::getenv("OMP_NUM_THREADS") ? omp_get_max_threads() * r.local_size
                                                   : static_cast<int>(std::thread::hardware_concurrency());
  if (workers == 0) workers = 1;
  const int threads = std::max(1, cores / std::max(1, r.local_size * workers));
  for (int w = 0; w < workers; ++w) out.push_back(make_cpu_backend(threads));
  return out;
}

/// How the settings an atlas was begun with differ from what this build resolves the same job
/// to (empty: they agree). Atlases from before `resolved_settings` was stored have `solver`.
std::string settings_changed_since(const AtlasIdentity& id, const Job& job) {
  if (!id.resolved_settings.empty()) return settings_difference(id.resolved_settings, resolved_settings(job));
  if (!id.solver.empty()) {  // written with six decimals before it was exact: compared as then written
    const std::string exact = settings_difference(id.solver, solver_description(resolved_solver(job)));
    return exact.empty() || settings_difference(id.solver, solver_description(resolved_solver(job), true)).empty() ? "" : exact;
  }
  return "";
}

/// The lock of the atlas held by rank 0 for the whole run; a forced stop removes it too.
struct HeldLock {
  std::unique_ptr<AtlasLock> lock;
  ~HeldLock() {
    if (!lock) return;
    keep_on_forced_stop(lock->path());
    lock.reset();
  }
};

/// Removes what earlier creations left at `out` (they held the lock, as this run now does, so
/// none of them is running): the next run or status says so and cleans up.
void remove_leftover_creations(const std::string& out) {
  for (const std::string& f : leftover_creations(out)) {
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(f, ec);
    if (std::remove(f.c_str()) == 0)
      spdlog::warn("removed {} ({}), left by a creation that did not finish", f, format_bytes(ec ? 0.0 : double(bytes)));
  }
}

/// What rank 0 decided about the atlas path, before anything is written.
struct AtlasDecision {
  AtlasAction action = AtlasAction::create;
  std::string refusal;
  std::vector<unsigned char> complete;  ///< per tile, resuming: its results are all there
  std::size_t recompute = 0;            ///< tiles marked done whose results are not all there
  std::string recompute_why;
};

AtlasDecision decide(const RunArguments& a, const Job& job, const ScanSpace& space, const Ranks& r, HeldLock& held) {
  AtlasDecision d;
  const auto refuse = [&](const std::string& why) {
    d.action = AtlasAction::refuse;
    d.refusal = why;
    return d;
  };
  // Before anything else: the job must fit (nothing is allocated for a job that cannot).
  // Tiles in flight on the host: each worker's, or those a GPU's kernel holds (--kernel-tiles).
  const bool gpu = a.backend == "cuda" || (a.backend == "auto" && cuda_device_count() > 0);
  const int kernel_tiles = gpu ? resolved_kernel_tiles(a) : 0;
  const int workers = std::max(a.workers > 0 ? a.workers : (kernel_tiles > 0 ? 1 : 2), kernel_tiles);
  const AtlasBudget budget = atlas_budget(job, space, workers);
  if (space.problem_count() > max_problems || space.tile_count() > max_tiles)
    return refuse(budget_problem(job, space, budget, a.out, 0, r.local_size));
  // The lock lives beside the atlas: its folder must exist and be writable (also to resume).
  if (const std::string folder = output_folder_problem(a.out, "--out"); !folder.empty()) return refuse(folder);
  held.lock = AtlasLock::acquire(a.out, [] { stop_requested() = true; });  // InputError names the holder
  remove_on_forced_stop(held.lock->path());
  remove_leftover_creations(a.out);
  if (const long long restored = roll_back(a.out); restored >= 0)
    spdlog::warn("{}: rolled back a batch addition that did not finish ({} of old bytes restored): the atlas is as it was before it",
                 a.out, format_bytes(static_cast<double>(restored)));
  const AtlasIdentity id = inspect_atlas(a.out);
  if (id.exists && !id.is_atlas && id.format.empty()) return refuse(id.problem + ": left as it is (choose another --out)");
  if (id.exists && !id.is_atlas && !a.restart)  // an atlas of another layout
    return refuse(id.problem + "; --restart replaces it (its results are lost)");
  if (id.is_atlas && id.job_hash != job.hash && !a.restart)
    return refuse(a.out + " belongs to a different job (job hash " + id.job_hash + ", this job " + job.hash + "; " +
                  job_difference(id.job_text, job.text) + "); use --restart to replace it, or another --out");
  if (id.is_atlas && !a.restart) {
    const std::string changed = settings_changed_since(id, job);
    if (!changed.empty())
      return refuse(a.out + " was begun by a build that resolves this job to other settings (" + changed + "; begun by " +
                    build_name(id.code_version) + "): resuming would mix tiles computed two ways. Use --restart "
                    "to replace it, another --out, or the build that began it");
    if (id.resolved_problem.empty())
      spdlog::warn("{} predates the resolved_problem attribute: its model source and numerical core cannot be compared", a.out);
    else if (const std::string other = settings_difference(id.resolved_problem, resolved_problem(job)); !other.empty())
      return refuse(a.out + " was begun on another resolved problem (" + other + "; begun by " + build_name(id.code_version) +
                    "): resuming would mix tiles computed two ways. Use --restart to replace it, another --out, or the build that began it");
    AtlasCheck check;
    try {
      check = check_atlas(a.out, true);
    } catch (const std::runtime_error& e) {
      check.damage = std::string("it cannot be read (") + e.what() + ")";
    }
    if (!check.damage.empty())
      return refuse(a.out + " is damaged: " + check.damage + ". `--restart` replaces it (its results are lost), or choose another --out");
    d.action = AtlasAction::resume;
    d.complete = std::move(check.complete);
    d.recompute = check.unfinished_done.size();
    d.recompute_why = check.first_unfinished;
    if (id.code_version != build_description()) {
      const std::string theirs = build_name(id.code_version), mine = build_name(build_description());
      spdlog::warn("resuming {}, begun by another build ({}; this is {}): the resolved settings agree", a.out,
                   theirs == mine ? "the same version, configured otherwise" : theirs, mine);
    }
    return d;
  }
  // A new atlas is written beside the path, then renamed: it must fit.
  const double cap = a.max_atlas_size.empty() ? 0 : parse_size(a.max_atlas_size, "--max-atlas-size");
  const std::string too_big = budget_problem(job, space, budget, a.out, cap, r.local_size);
  if (!too_big.empty()) return refuse(too_big);
  const FileSystemSpace fs = file_system_of(a.out);
  spdlog::info("{}: {} problems in {} tiles; the atlas takes about {} ({} free on {}), about {} of memory per rank", a.out,
               space.problem_count(), space.tile_count(), format_bytes(budget.atlas_bytes), format_bytes(fs.free_bytes),
               describe_file_system(fs, a.out), format_bytes(budget.rank_memory_bytes));
  return d;
}

/// Creates the atlas on rank 0 (stopped by a signal between its steps); every rank learns the
/// outcome: 0 created, 1 failed (`error`), 2 stopped.
int create_on_rank0(const RunArguments& a, const Job& job, const ScanSpace& space, const Ranks& r, std::string& error) {
  int outcome = 0;
  if (r.rank == 0) {
    const std::string tmp = creating_path(a.out);
    remove_on_forced_stop(tmp);
    try {
      const auto phase = std::chrono::steady_clock::now();
      create_atlas(a.out, job, space, &stop_requested());
      spdlog::info("created {}: {} problems in {} tiles of up to {} (dimensions {})", a.out, space.problem_count(),
                   space.tile_count(), job.tile_size, fmt::join(space.dim_names(), " x "));
      spdlog::debug("atlas created in {:.3f} s", seconds_since(phase));
    } catch (const CreationStopped& e) {
      outcome = 2;
    } catch (const std::exception& e) {
      outcome = 1;
      error = e.what();
    }
    keep_on_forced_stop(tmp);
  }
  MPI_Bcast(&outcome, 1, MPI_INT, 0, r.world);
  broadcast_string(error, r.world);
  return outcome;
}

int scan(const RunArguments& a, const Ranks& r) {
  auto phase = std::chrono::steady_clock::now();
  const Job job = load_job(a.job, a.sets);
  const std::string backend = backend_for_model(a.backend, job.model);  // before anything is written
  const ScanSpace space(job);
  spdlog::debug("job read in {:.3f} s", seconds_since(phase));

  // Rank 0 takes the atlas's lock and decides what happens to it; every rank learns it.
  HeldLock held;
  AtlasDecision decision;
  if (r.rank == 0) {
    try {
      decision = decide(a, job, space, r, held);
    } catch (const InputError& e) {
      decision.action = AtlasAction::refuse;
      decision.refusal = e.what();
    }
  }
  int action = static_cast<int>(decision.action);
  MPI_Bcast(&action, 1, MPI_INT, 0, r.world);
  broadcast_string(decision.refusal, r.world);
  if (action == static_cast<int>(AtlasAction::refuse)) throw InputError(decision.refusal);

  phase = std::chrono::steady_clock::now();
  auto backends = choose_backends(backend, a.workers, resolved_kernel_tiles(a), r);
  spdlog::debug("backend ready in {:.3f} s", seconds_since(phase));

  if (action == static_cast<int>(AtlasAction::create)) {
    std::string creation_error;
    const int outcome = create_on_rank0(a, job, space, r, creation_error);
    if (outcome == 1) throw std::runtime_error(creation_error);
    if (outcome == 2) {
      if (r.rank == 0) spdlog::info("stopped while creating {}: nothing was written (run again to start it)", a.out);
      return exit_interrupted;
    }
  }

  std::vector<unsigned char> done(static_cast<std::size_t>(space.tile_count()), 0);
  if (r.rank == 0 && action == static_cast<int>(AtlasAction::resume)) {
    done = std::move(decision.complete);  // the integrity check's reading of the progress table
    if (decision.recompute)
      spdlog::warn("{}: {} tile(s) marked done hold no complete results ({}): computing them again", a.out,
                   decision.recompute, decision.recompute_why);
  }
  if (r.rank == 0 && static_cast<long long>(done.size()) != space.tile_count())
    throw std::runtime_error(a.out + ": progress table has the wrong size");
  broadcast_bytes(done, r.world);
  const int code = run_tiles(a, r, job, space, done, backends, ScanPart{"", 0, "", action == static_cast<int>(AtlasAction::resume)});
  if (code != 0 || !job.refine.present) return code;
  return run_levels(a, r, job, backends);
}

}  // namespace

int run_scan(const RunArguments& a, const std::string& log_level) {
  // Starting the CUDA driver takes a good part of a second on a GPU machine: it runs while MPI
  // starts (it touches no device, so the rank-to-GPU choice is still made later).
  const auto process_start = std::chrono::steady_clock::now();
  install_stop_handlers();  // a signal during MPI's start counts too
  std::thread cuda_start;
  if (a.backend != "cpu") cuda_start = std::thread([] { cuda_device_count(); });
  const int provided = start_mpi();
  const double mpi_seconds = seconds_since(process_start);
  if (cuda_start.joinable()) cuda_start.join();
  const Ranks r = discover_ranks();
  int code = 0;
  try {
    init_logging(r.rank, log_level);
    spdlog::debug("MPI started in {:.3f} s, CUDA driver by {:.3f} s", mpi_seconds, seconds_since(process_start));
    if (provided < MPI_THREAD_MULTIPLE && r.size > 1)
      throw std::runtime_error("the MPI library does not provide MPI_THREAD_MULTIPLE, which scans over several ranks need");
    install_stop_handlers();
    code = scan(a, r);
  } catch (const InputError& e) {
    if (r.rank == 0) std::fprintf(stderr, "odeatlas: error: %s\n", e.what());
    code = 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "odeatlas: error (rank %d): %s\n", r.rank, e.what());
    code = 1;
    if (r.size > 1) MPI_Abort(r.world, 1);
  }
  MPI_Finalize();
  return code;
}

}  // namespace odeatlas

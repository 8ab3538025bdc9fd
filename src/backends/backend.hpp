// The backend interface: run a batch of problems, or trace one, on the CPU or a GPU.
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "kernels/outputs.hpp"
#include "kernels/settings.hpp"
#include "kernels/status.hpp"

namespace odeatlas {

/// Solver choice and settings as given at run time (tolerances per component: one value
/// applies to every component).
struct SolverOptions {
  std::string method = "rkck45";
  std::vector<double> rtol{1e-8};
  std::vector<double> atol{1e-8};
  StepControl control;
  /// events.probes < 0 (the default): resolved_event_probes's choice (watched_events.hpp).
  EventControl events = [] {
    EventControl c;
    c.probes = -1;
    return c;
  }();
  double fixed_step = 0.0;
  long long max_steps = 100000000;
  /// The tangent vector's error tolerance relative to |w| (Lyapunov exponents; kernels/
  /// tangent_substeps.hpp); 0: resolved_tangent_tolerance's default.
  double tangent_tolerance = 0.0;
  /// Look for every event of the model, also the pure detections a batch neither stops at nor
  /// records (watched_events, src/backends/batch_setup.hpp).
  bool watch_all_events = false;
};

/// The default tangent tolerance is never tighter than this (resolved_tangent_tolerance).
constexpr double tightest_default_tangent_tolerance = 1e-6;

/// The tangent vector's tolerance (SolverOptions::tangent_tolerance) unless set: ten times the
/// smallest of the system's tolerances, and no tighter than 1e-6. Ten: at the system's own
/// tolerance w's test fails on about half of Lorenz's steps and the substeps double the work,
/// while the exponents move by 1e-7. 1e-6: on the paper campaign's problems at its 1e-10, w's
/// substeps were a quarter of all evaluations at 1e-9 and are 1.2 % at 1e-6, while the
/// exponents stay within 4e-5 of a 1e-12 reference on 90 % of them, as at 1e-9, far below the
/// finite-time estimate's own error (docs/validation.md, "The tangent vector's tolerance").
inline double resolved_tangent_tolerance(const SolverOptions& o, int system_dimension) {
  if (o.tangent_tolerance > 0) return o.tangent_tolerance;
  double smallest = HUGE_VAL;
  for (int i = 0; i < system_dimension; ++i)
    smallest = std::min(smallest, std::max(o.rtol[static_cast<std::size_t>(i) % o.rtol.size()],
                                           o.atol[static_cast<std::size_t>(i) % o.atol.size()]));
  return std::max(tightest_default_tangent_tolerance, 10 * smallest);
}

/// A batch of problems of one model, in structure-of-arrays layout ([row * count + problem]).
struct BatchRequest {
  std::string model;
  SolverOptions solver;
  Protocol protocol;
  long long count = 0;
  std::vector<double> y0;      ///< dimension rows
  std::vector<double> params;  ///< parameter rows
  /// Per-problem section periods (a global section of dual-frequency forcing); empty: all use
  /// protocol.section_period. With them, each problem ends after its own transient + recorded periods.
  std::vector<double> section_periods;
  /// What to keep (the outputs of kernels/outputs.hpp; always_recorded come whatever is asked).
  /// By default the final state, the step counts and the event counts; a scan keeps only what
  /// its fields need (a tile of a million problems spends more time allocating and copying
  /// unused outputs than integrating).
  OutputSet outputs{Output::final_time, Output::final_state, Output::status, Output::accepted,
                    Output::rejected, Output::rhs_evaluations, Output::event_counts};
  int section_points = 0;       ///< the section ring keeps the last K recorded samples (0: all recorded)
  int max_period = 6;           ///< the period output looks for periods 1..max_period
  double period_tolerance = 1e-6;
  double winding_hysteresis = 1e-6;
  /// Count the FP64 operations of the batch kernel with the GPU's hardware counters (CUDA
  /// only; the CPU backend ignores it). The counted run is the timed run, in one pass; off
  /// under an outside profiler such as Nsight Compute, which the counters would contend with.
  bool count_fp64 = false;
  /// When set during a run, the remaining problems are skipped (the result is then unusable):
  /// how a signal abandons a tile in flight.
  const std::atomic<bool>* cancel = nullptr;
};

/// A batch's outputs, [row][problem] each (kernels/outputs.hpp; the section ring is
/// [slot][component][problem], recorded sample j in slot j % slots); empty when not recorded.
struct BatchResult {
  int dimension = 0;  ///< rows of the state outputs (2n + 1 for a variational run)
  template <Output O>
  std::vector<output_element_t<O>>& get() { return buffer<output_element_t<O>>(O); }
  template <Output O>
  const std::vector<output_element_t<O>>& get() const { return buffer<output_element_t<O>>(O); }
  /// The storage of output `o`, whose element type is T.
  template <class T>
  std::vector<T>& buffer(Output o) { return pick<T>(*this, o); }
  template <class T>
  const std::vector<T>& buffer(Output o) const { return pick<T>(*this, o); }
  /// Elements of output `o` (rows x problems; 0: not recorded).
  std::size_t size(Output o) const;
  double kernel_seconds = 0;            ///< the integration itself (GPU: the kernel, without transfers)
  // With BatchRequest::count_fp64 on a GPU (all NaN otherwise):
  double fp64_operations = NAN;        ///< FP64 operations of the kernel (2 x FMA + add + mul)
  double fp64_pipe_utilisation = NAN;  ///< FP64 pipe busy, % of peak while SMs were active (NaN: not counted)
  double fp64_peak_flops = NAN;        ///< the GPU's FP64 peak, FLOP/s (NaN: not known for this GPU)
  std::string fp64_unavailable;        ///< why fp64_operations is NaN although counting was asked

 private:
  template <class T, class Self>
  static auto& pick(Self& self, Output o) {
    const std::size_t k = static_cast<std::size_t>(o);
    if constexpr (std::is_same_v<T, int>) return self.i32_[k];
    else if constexpr (std::is_same_v<T, long long>) return self.i64_[k];
    else return self.f64_[k];
  }
  std::vector<int> i32_[output_count];
  std::vector<long long> i64_[output_count];
  std::vector<double> f64_[output_count];
};

struct TraceRequest {
  std::string model;
  SolverOptions solver;
  Protocol protocol;
  std::vector<double> y0;
  std::vector<double> params;
  bool steps = false;            ///< a row per accepted step
  long long max_rows = 1000000;  ///< rows kept; more is an error the caller reports
};

struct TraceResult {
  std::vector<int> kinds;      ///< TraceKind, or the event index
  std::vector<double> rows;    ///< (t, y1..yn) per row
  long long rows_produced = 0;  ///< may exceed kinds.size(): the trace was cut
  int status = 0;
  long long accepted = 0, rejected = 0, rhs_evaluations = 0;
};

/// A sequence of batches of one kind (a scan's tiles: the same model, method, settings,
/// protocol and outputs; only the problems differ), computed by Backend::run_stream, which may
/// hold several at once and hand them back in any order.
class BatchStream {
 public:
  virtual ~BatchStream() = default;
  /// The problems of the largest batch the stream will hand out.
  virtual long long largest_batch() const = 0;
  /// At most this many batches will be handed out (a kernel holds no more tile slots).
  virtual long long batch_count() const = 0;
  /// Fills the next batch and its tag; false when none is left (or a stop was asked for).
  virtual bool next(BatchRequest& request, long long& tag) = 0;
  /// Batch `tag` is computed: `seconds` from its hand-over to the backend to its results.
  virtual void done(long long tag, BatchRequest&& request, BatchResult&& result, double seconds) = 0;
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string name() const = 0;
  virtual void run(const BatchRequest& request, BatchResult& result) = 0;
  /// Computes the stream's batches until next() says none is left. By default one at a time
  /// through run(); the CUDA backend can hold many tiles in one kernel's queue (`--kernel-tiles`),
  /// so that one tile's slowest problems overlap the next tiles instead of idling the GPU.
  virtual void run_stream(BatchStream& stream);
  virtual TraceResult trace(const TraceRequest& request) = 0;
};

/// `threads`: the OpenMP threads of its loop over problems (0: omp_get_max_threads()).
std::unique_ptr<Backend> make_cpu_backend(int threads = 0);
/// The CUDA backend on GPU `device`; throws std::runtime_error when the build has no CUDA or
/// that GPU is not usable. `kernel_tiles` > 0: run_stream holds up to that many tiles in one
/// kernel's queue (cuda_tile_ring.hpp); 0: one kernel a tile.
std::unique_ptr<Backend> make_cuda_backend(int device = 0, int kernel_tiles = 0);
/// GPUs visible to this process (0 without CUDA).
int cuda_device_count();
/// The backend that `wanted` (auto, cpu, cuda) means for `model`: auto is the CPU for a model
/// without CUDA entries (one compiled at run time, for now); InputError for cuda then.
std::string backend_for_model(const std::string& wanted, const std::string& model);
/// "cpu", "cuda" or "auto" (CUDA when a GPU is usable, else the CPU).
std::unique_ptr<Backend> make_backend(const std::string& name);
/// Whether make_cuda_backend() would succeed; `why` says why not.
bool cuda_usable(std::string* why = nullptr);
/// For `--backend cuda`: InputError (exit 2, before any work) saying why the CUDA backend cannot
/// be used here: this build has none, or no GPU is usable. One rule for every command.
void require_cuda();

/// Trims a trace's buffers to the rows kept and fills in how the trajectory ended
/// (counters: accepted, rejected, right-hand-side evaluations).
void finish_trace(TraceResult& out, long long rows_produced, int dimension, Status status,
                  const long long counters[3]);

}  // namespace odeatlas

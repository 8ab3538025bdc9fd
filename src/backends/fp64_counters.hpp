// FP64 work of one kernel launch from the GPU's hardware counters (CUPTI range profiler), and
// the FP64 peak of a GPU it is compared with. CUDA builds only; `odeatlas bench` shows both.
#pragma once

#include <cmath>
#include <memory>
#include <string>

namespace odeatlas {

/// What the counters saw between start() and stop().
struct Fp64Count {
  /// Floating-point operations: 2 x DFMA + DADD + DMUL thread instructions (predicated on).
  double operations = NAN;
  /// sm__pipe_fp64_cycles_active.avg.pct_of_peak_sustained_active, in percent; NaN when it did
  /// not fit in the one pass with the instruction counters.
  double pipe_utilisation = NAN;
  /// Why `operations` is NaN ("call: CUPTI's reason"); empty when it was counted.
  std::string unavailable;
};

/// Counts the FP64 instructions of the work between start() and stop() on the CUDA context
/// current at construction, which must be the primary context of GPU `device`. The profiled
/// run is the run itself: one pass, no replay, so nothing is launched twice and the results are
/// those of an uncounted run. Every failure (no CUPTI, no permission to profile, another
/// profiler such as Nsight Compute active, metrics that need several passes) ends up in
/// Fp64Count::unavailable; nothing throws. One object counts one start()/stop().
class Fp64Counters {
 public:
  explicit Fp64Counters(int device);
  ~Fp64Counters();
  Fp64Counters(const Fp64Counters&) = delete;
  Fp64Counters& operator=(const Fp64Counters&) = delete;

  /// Right before the launch (setting up happened in the constructor, outside any timing).
  void start();
  /// After the stream has been synchronised.
  Fp64Count stop();

 private:
  struct Session;  ///< the CUPTI objects and images (only in builds with CUPTI)
  std::unique_ptr<Session> session_;
  std::string unavailable_;
};

/// Peak FP64 rate of GPU `device` in FLOP/s: multiprocessors x FP64 FMA lanes per multiprocessor
/// x 2 x the peak clock. NaN for a GPU whose lane count is not known here.
double fp64_peak_flops(int device);

}  // namespace odeatlas

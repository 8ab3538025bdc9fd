// FP64 instruction counts of one kernel launch through the CUPTI range profiler, and the FP64
// peak of a GPU (see fp64_counters.hpp). Without CUPTI the counters say so and count nothing.
#include "src/backends/fp64_counters.hpp"

#include <cuda_runtime.h>

#include <cstdint>
#include <exception>
#include <initializer_list>
#include <vector>

#ifdef ODEATLAS_HAVE_CUPTI
#include <cuda.h>
#include <cupti_profiler_host.h>
#include <cupti_profiler_target.h>
#include <cupti_range_profiler.h>
#include <cupti_result.h>
#include <cupti_target.h>
#endif

namespace odeatlas {
namespace {

/// FP64 fused multiply-add units per multiprocessor, by compute capability (CUDA C++
/// Programming Guide, arithmetic instruction throughput: 64-bit add, multiply and multiply-add
/// results per clock cycle per multiprocessor); 0 where not known here (the x.y parts with
/// y > 0 have few FP64 units and are not tabulated).
int fp64_lanes_per_multiprocessor(int major, int minor) {
  if (minor != 0) return 0;
  switch (major) {
    case 6: case 7: case 8: return 32;  // P100, V100, A100
    case 9: case 10: return 64;         // H100 / H200, B200
    default: return 0;
  }
}

}  // namespace

double fp64_peak_flops(int device) {
  int multiprocessors = 0, clock_khz = 0, major = 0, minor = 0;
  if (cudaDeviceGetAttribute(&multiprocessors, cudaDevAttrMultiProcessorCount, device) != cudaSuccess ||
      cudaDeviceGetAttribute(&clock_khz, cudaDevAttrClockRate, device) != cudaSuccess ||
      cudaDeviceGetAttribute(&major, cudaDevAttrComputeCapabilityMajor, device) != cudaSuccess ||
      cudaDeviceGetAttribute(&minor, cudaDevAttrComputeCapabilityMinor, device) != cudaSuccess)
    return NAN;
  const int lanes = fp64_lanes_per_multiprocessor(major, minor);
  if (lanes == 0 || multiprocessors <= 0 || clock_khz <= 0) return NAN;
  return static_cast<double>(multiprocessors) * lanes * 2.0 * clock_khz * 1e3;  // an FMA is two operations
}

#ifdef ODEATLAS_HAVE_CUPTI
namespace {

/// The counters, in the order EvaluateToGpuValues returns their values: three instruction
/// counts, then the pipe utilisation, the one left out when all four do not fit in one pass.
constexpr const char* metric_names[] = {
    "smsp__sass_thread_inst_executed_op_dfma_pred_on.sum",
    "smsp__sass_thread_inst_executed_op_dadd_pred_on.sum",
    "smsp__sass_thread_inst_executed_op_dmul_pred_on.sum",
    "sm__pipe_fp64_cycles_active.avg.pct_of_peak_sustained_active",
};
constexpr std::size_t all_metrics = sizeof(metric_names) / sizeof(metric_names[0]);
constexpr std::size_t instruction_metrics = 3;
constexpr const char* range_name = "odeatlas batch kernel";

/// "call: CUPTI's reason" for a failed call; empty for success.
std::string failure(const char* call, CUptiResult result) {
  if (result == CUPTI_SUCCESS) return {};
  const char* reason = nullptr;
  if (cuptiGetResultString(result, &reason) != CUPTI_SUCCESS || !reason) reason = "unknown CUPTI error";
  std::string text = std::string(call) + ": " + reason;
  if (result == CUPTI_ERROR_INSUFFICIENT_PRIVILEGES)
    text += " (GPU performance counters need root or the driver option NVreg_RestrictProfilingToAdminUsers=0)";
  return text;
}

/// cuptiProfilerInitialize, once per process: its failure, empty when it succeeded.
const std::string& profiler_initialisation() {
  static const std::string failed = [] {
    CUpti_Profiler_Initialize_Params p{};
    p.structSize = CUpti_Profiler_Initialize_Params_STRUCT_SIZE;
    return failure("cuptiProfilerInitialize", cuptiProfilerInitialize(&p));
  }();
  return failed;
}

/// The current CUDA context (null, with `why`, when there is none). cuCtxGetCurrent comes
/// through the runtime's driver entry point: linking the driver library (libcuda.so.1)
/// directly would keep odeatlas from even starting on a machine without an NVIDIA driver.
CUcontext current_context(std::string& why) {
  void* entry = nullptr;
  cudaDriverEntryPointQueryResult found = cudaDriverEntryPointSymbolNotFound;
  const cudaError_t e = cudaGetDriverEntryPointByVersion("cuCtxGetCurrent", &entry, CUDART_VERSION, cudaEnableDefault, &found);
  if (e != cudaSuccess || found != cudaDriverEntryPointSuccess || !entry) {
    why = std::string("cudaGetDriverEntryPointByVersion(cuCtxGetCurrent): ") +
          (e != cudaSuccess ? cudaGetErrorString(e) : "not found in the driver");
    return nullptr;
  }
  using CtxGetCurrent = CUresult (*)(CUcontext*);
  CUcontext context = nullptr;
  if (reinterpret_cast<CtxGetCurrent>(entry)(&context) != CUDA_SUCCESS || !context) {
    why = "cuCtxGetCurrent: no current CUDA context";
    return nullptr;
  }
  return context;
}

}  // namespace

/// One range-profiler session on one context: host object (metric scheduling), range profiler
/// object, and the config and counter data images they use; torn down in reverse on destruction.
struct Fp64Counters::Session {
  CUcontext context = nullptr;
  std::vector<const char*> metrics;  ///< those configured: all, or the instruction counters only
  std::vector<std::uint8_t> config, counter_data;
  CUpti_Profiler_Host_Object* host = nullptr;
  CUpti_RangeProfiler_Object* profiler = nullptr;
  bool started = false, pushed = false;

  Session() = default;
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  ~Session() {
    end_range();
    if (profiler) {
      CUpti_RangeProfiler_Disable_Params p{};
      p.structSize = CUpti_RangeProfiler_Disable_Params_STRUCT_SIZE;
      p.pRangeProfilerObject = profiler;
      cuptiRangeProfilerDisable(&p);
    }
    release_host();
  }

  /// Everything before the launch that takes time: chip, counter availability, the config of
  /// one pass, the range profiler enabled and configured. Returns the failure, empty on success.
  std::string open(int device) {
    std::string why;
    context = current_context(why);
    if (!context) return why;

    CUpti_Device_GetChipName_Params chip{};
    chip.structSize = CUpti_Device_GetChipName_Params_STRUCT_SIZE;
    chip.deviceIndex = static_cast<std::size_t>(device);
    if (!(why = failure("cuptiDeviceGetChipName", cuptiDeviceGetChipName(&chip))).empty()) return why;
    const std::string chip_name = chip.pChipName ? chip.pChipName : "";

    // Which counters this context can read now (fails while another profiler holds the GPU).
    CUpti_Profiler_GetCounterAvailability_Params available{};
    available.structSize = CUpti_Profiler_GetCounterAvailability_Params_STRUCT_SIZE;
    available.ctx = context;
    if (!(why = failure("cuptiProfilerGetCounterAvailability", cuptiProfilerGetCounterAvailability(&available))).empty())
      return why;
    std::vector<std::uint8_t> availability(available.counterAvailabilityImageSize);
    available.pCounterAvailabilityImage = availability.data();
    if (!(why = failure("cuptiProfilerGetCounterAvailability", cuptiProfilerGetCounterAvailability(&available))).empty())
      return why;

    // The timed run is the counted one, so the metrics must fit in one pass: all of them, else
    // without the pipe utilisation.
    std::size_t passes = 0;
    for (const std::size_t count : {all_metrics, instruction_metrics}) {
      if (!(why = configure_host(chip_name, availability, count, passes)).empty()) return why;
      if (passes == 1) break;
    }
    if (passes != 1)
      return "the FP64 instruction counters need " + std::to_string(passes) + " passes on " + chip_name +
             "; odeatlas counts the timed run itself, in one";

    CUpti_RangeProfiler_Enable_Params enable{};
    enable.structSize = CUpti_RangeProfiler_Enable_Params_STRUCT_SIZE;
    enable.ctx = context;
    if (!(why = failure("cuptiRangeProfilerEnable", cuptiRangeProfilerEnable(&enable))).empty()) return why;
    profiler = enable.pRangeProfilerObject;

    CUpti_RangeProfiler_GetCounterDataSize_Params size{};
    size.structSize = CUpti_RangeProfiler_GetCounterDataSize_Params_STRUCT_SIZE;
    size.pRangeProfilerObject = profiler;
    size.pMetricNames = metrics.data();
    size.numMetrics = metrics.size();
    size.maxNumOfRanges = 1;
    size.maxNumRangeTreeNodes = 1;
    if (!(why = failure("cuptiRangeProfilerGetCounterDataSize", cuptiRangeProfilerGetCounterDataSize(&size))).empty())
      return why;
    counter_data.assign(size.counterDataSize, 0);

    CUpti_RangeProfiler_CounterDataImage_Initialize_Params image{};
    image.structSize = CUpti_RangeProfiler_CounterDataImage_Initialize_Params_STRUCT_SIZE;
    image.pRangeProfilerObject = profiler;
    image.counterDataSize = counter_data.size();
    image.pCounterData = counter_data.data();
    if (!(why = failure("cuptiRangeProfilerCounterDataImageInitialize", cuptiRangeProfilerCounterDataImageInitialize(&image)))
             .empty())
      return why;

    // One user-defined range, not nested, one pass of this process's own run (no replay).
    CUpti_RangeProfiler_SetConfig_Params set{};
    set.structSize = CUpti_RangeProfiler_SetConfig_Params_STRUCT_SIZE;
    set.pRangeProfilerObject = profiler;
    set.configSize = config.size();
    set.pConfig = config.data();
    set.counterDataImageSize = counter_data.size();
    set.pCounterDataImage = counter_data.data();
    set.range = CUPTI_UserRange;
    set.replayMode = CUPTI_UserReplay;
    set.maxRangesPerPass = 1;
    set.numNestingLevels = 1;
    set.minNestingLevel = 1;
    set.passIndex = 0;
    set.targetNestingLevel = 1;
    return failure("cuptiRangeProfilerSetConfig", cuptiRangeProfilerSetConfig(&set));
  }

  /// A fresh host object scheduling the first `count` metrics; `passes` they need.
  std::string configure_host(const std::string& chip, const std::vector<std::uint8_t>& availability, std::size_t count,
                             std::size_t& passes) {
    release_host();
    metrics.assign(metric_names, metric_names + count);
    std::string why;
    CUpti_Profiler_Host_Initialize_Params init{};
    init.structSize = CUpti_Profiler_Host_Initialize_Params_STRUCT_SIZE;
    init.profilerType = CUPTI_PROFILER_TYPE_RANGE_PROFILER;
    init.pChipName = chip.c_str();
    init.pCounterAvailabilityImage = availability.data();
    if (!(why = failure("cuptiProfilerHostInitialize", cuptiProfilerHostInitialize(&init))).empty()) return why;
    host = init.pHostObject;

    CUpti_Profiler_Host_ConfigAddMetrics_Params add{};
    add.structSize = CUpti_Profiler_Host_ConfigAddMetrics_Params_STRUCT_SIZE;
    add.pHostObject = host;
    add.ppMetricNames = metrics.data();
    add.numMetrics = metrics.size();
    if (!(why = failure("cuptiProfilerHostConfigAddMetrics", cuptiProfilerHostConfigAddMetrics(&add))).empty()) return why;

    CUpti_Profiler_Host_GetConfigImageSize_Params size{};
    size.structSize = CUpti_Profiler_Host_GetConfigImageSize_Params_STRUCT_SIZE;
    size.pHostObject = host;
    if (!(why = failure("cuptiProfilerHostGetConfigImageSize", cuptiProfilerHostGetConfigImageSize(&size))).empty())
      return why;
    config.assign(size.configImageSize, 0);

    CUpti_Profiler_Host_GetConfigImage_Params image{};
    image.structSize = CUpti_Profiler_Host_GetConfigImage_Params_STRUCT_SIZE;
    image.pHostObject = host;
    image.configImageSize = config.size();
    image.pConfigImage = config.data();
    if (!(why = failure("cuptiProfilerHostGetConfigImage", cuptiProfilerHostGetConfigImage(&image))).empty()) return why;

    CUpti_Profiler_Host_GetNumOfPasses_Params count_passes{};
    count_passes.structSize = CUpti_Profiler_Host_GetNumOfPasses_Params_STRUCT_SIZE;
    count_passes.configImageSize = config.size();
    count_passes.pConfigImage = config.data();
    if (!(why = failure("cuptiProfilerHostGetNumOfPasses", cuptiProfilerHostGetNumOfPasses(&count_passes))).empty())
      return why;
    passes = count_passes.numOfPasses;
    return {};
  }

  std::string start() {
    CUpti_RangeProfiler_Start_Params begin{};
    begin.structSize = CUpti_RangeProfiler_Start_Params_STRUCT_SIZE;
    begin.pRangeProfilerObject = profiler;
    std::string why = failure("cuptiRangeProfilerStart", cuptiRangeProfilerStart(&begin));
    if (!why.empty()) return why;
    started = true;
    CUpti_RangeProfiler_PushRange_Params push{};
    push.structSize = CUpti_RangeProfiler_PushRange_Params_STRUCT_SIZE;
    push.pRangeProfilerObject = profiler;
    push.pRangeName = range_name;
    if (!(why = failure("cuptiRangeProfilerPushRange", cuptiRangeProfilerPushRange(&push))).empty()) return why;
    pushed = true;
    return {};
  }

  std::string stop(Fp64Count& count) {
    if (!started) return "Fp64Counters::stop() without start()";
    bool all_passes_submitted = false;
    std::string why = end_range(&all_passes_submitted);
    if (!why.empty()) return why;
    if (!all_passes_submitted) return "cuptiRangeProfilerStop: the pass did not cover all the metrics";

    CUpti_RangeProfiler_DecodeData_Params decode{};
    decode.structSize = CUpti_RangeProfiler_DecodeData_Params_STRUCT_SIZE;
    decode.pRangeProfilerObject = profiler;
    if (!(why = failure("cuptiRangeProfilerDecodeData", cuptiRangeProfilerDecodeData(&decode))).empty()) return why;
    if (decode.numOfRangeDropped > 0) return "cuptiRangeProfilerDecodeData: the range was dropped";

    CUpti_RangeProfiler_GetCounterDataInfo_Params info{};
    info.structSize = CUpti_RangeProfiler_GetCounterDataInfo_Params_STRUCT_SIZE;
    info.pCounterDataImage = counter_data.data();
    info.counterDataImageSize = counter_data.size();
    if (!(why = failure("cuptiRangeProfilerGetCounterDataInfo", cuptiRangeProfilerGetCounterDataInfo(&info))).empty())
      return why;
    if (info.numTotalRanges == 0) return "cuptiRangeProfilerGetCounterDataInfo: no range was recorded";

    std::vector<double> values(metrics.size(), NAN);
    CUpti_Profiler_Host_EvaluateToGpuValues_Params evaluate{};
    evaluate.structSize = CUpti_Profiler_Host_EvaluateToGpuValues_Params_STRUCT_SIZE;
    evaluate.pHostObject = host;
    evaluate.pCounterDataImage = counter_data.data();
    evaluate.counterDataImageSize = counter_data.size();
    evaluate.rangeIndex = 0;
    evaluate.ppMetricNames = metrics.data();
    evaluate.numMetrics = metrics.size();
    evaluate.pMetricValues = values.data();
    if (!(why = failure("cuptiProfilerHostEvaluateToGpuValues", cuptiProfilerHostEvaluateToGpuValues(&evaluate))).empty())
      return why;
    count.operations = 2 * values[0] + values[1] + values[2];  // an FMA is two operations
    if (metrics.size() > instruction_metrics) count.pipe_utilisation = values[instruction_metrics];
    return {};
  }

  /// Closes the range and stops the profiler if they are open; the first failure.
  std::string end_range(bool* all_passes_submitted = nullptr) {
    std::string why;
    if (pushed) {
      CUpti_RangeProfiler_PopRange_Params pop{};
      pop.structSize = CUpti_RangeProfiler_PopRange_Params_STRUCT_SIZE;
      pop.pRangeProfilerObject = profiler;
      why = failure("cuptiRangeProfilerPopRange", cuptiRangeProfilerPopRange(&pop));
      pushed = false;
    }
    if (started) {
      CUpti_RangeProfiler_Stop_Params halt{};
      halt.structSize = CUpti_RangeProfiler_Stop_Params_STRUCT_SIZE;
      halt.pRangeProfilerObject = profiler;
      const std::string stopped = failure("cuptiRangeProfilerStop", cuptiRangeProfilerStop(&halt));
      if (why.empty()) why = stopped;
      if (all_passes_submitted) *all_passes_submitted = halt.isAllPassSubmitted != 0;
      started = false;
    }
    return why;
  }

  void release_host() {
    if (!host) return;
    CUpti_Profiler_Host_Deinitialize_Params p{};
    p.structSize = CUpti_Profiler_Host_Deinitialize_Params_STRUCT_SIZE;
    p.pHostObject = host;
    cuptiProfilerHostDeinitialize(&p);
    host = nullptr;
  }
};

Fp64Counters::Fp64Counters(int device) {
  try {
    unavailable_ = profiler_initialisation();
    if (!unavailable_.empty()) return;
    auto session = std::make_unique<Session>();
    unavailable_ = session->open(device);
    if (unavailable_.empty()) session_ = std::move(session);
  } catch (const std::exception& e) {
    unavailable_ = std::string("FP64 counters: ") + e.what();
  }
}

Fp64Counters::~Fp64Counters() = default;

void Fp64Counters::start() {
  if (!session_) return;
  try {
    unavailable_ = session_->start();
  } catch (const std::exception& e) {
    unavailable_ = std::string("FP64 counters: ") + e.what();
  }
  if (!unavailable_.empty()) session_.reset();
}

Fp64Count Fp64Counters::stop() {
  Fp64Count count;
  if (session_) {
    try {
      unavailable_ = session_->stop(count);
    } catch (const std::exception& e) {
      unavailable_ = std::string("FP64 counters: ") + e.what();
    }
    session_.reset();  // the profiler off as soon as the count is in
  } else if (unavailable_.empty()) {
    unavailable_ = "Fp64Counters: one object counts one start()/stop()";
  }
  if (!unavailable_.empty()) {
    count = Fp64Count{};
    count.unavailable = unavailable_;
  }
  return count;
}

#else  // built without CUPTI

struct Fp64Counters::Session {};

Fp64Counters::Fp64Counters(int) : unavailable_("odeatlas was built without CUPTI") {}
Fp64Counters::~Fp64Counters() = default;
void Fp64Counters::start() {}
Fp64Count Fp64Counters::stop() {
  Fp64Count count;
  count.unavailable = unavailable_;
  return count;
}

#endif

}  // namespace odeatlas

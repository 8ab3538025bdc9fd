// The CUDA backend: one thread per problem running the same kernels/ code as the CPU, state
// in registers, structure-of-arrays loads once at the start and stores once at the end; each
// backend works on its own stream, so several on one GPU overlap.
#include <cuda_runtime.h>

#include <algorithm>
#include <cstdlib>
#include <initializer_list>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "src/backends/backend.hpp"
#include "src/backends/dispatch.hpp"
#include "src/backends/fp64_counters.hpp"

namespace odeatlas {
namespace {

void check(cudaError_t e, const char* what) {
  if (e != cudaSuccess) throw std::runtime_error(std::string("CUDA: ") + what + ": " + cudaGetErrorString(e));
}

/// The index of the environment variable's value among `names` (`fallback` when it is unset).
int choice_from_environment(const char* variable, std::initializer_list<const char*> names, int fallback) {
  const char* value = std::getenv(variable);
  if (!value) return fallback;
  int index = 0;
  std::string known;
  for (const char* name : names) {
    if (std::string(value) == name) return index;
    known += std::string(index++ ? ", " : "") + name;
  }
  throw std::runtime_error(std::string(variable) + ": expected one of " + known + ", got '" + value + "'");
}

/// Owns one device allocation, ordered on a stream (cudaMallocAsync: freeing does not wait for
/// the work of other streams, so several tiles can be in flight on one GPU).
template <class T>
class DeviceArray {
 public:
  DeviceArray(std::size_t n, cudaStream_t stream) : n_(n), stream_(stream) {
    if (n) check(cudaMallocAsync(reinterpret_cast<void**>(&p_), n * sizeof(T), stream_), "cudaMallocAsync");
  }
  DeviceArray(const DeviceArray&) = delete;
  DeviceArray& operator=(const DeviceArray&) = delete;
  DeviceArray(DeviceArray&& o) noexcept : p_(o.p_), n_(o.n_), stream_(o.stream_) { o.p_ = nullptr; o.n_ = 0; }
  ~DeviceArray() { if (p_) cudaFreeAsync(p_, stream_); }
  T* get() const { return p_; }
  /// Copies on the stream; the host vector must live until the stream is synchronised.
  void upload(const std::vector<T>& h) {
    if (n_) check(cudaMemcpyAsync(p_, h.data(), n_ * sizeof(T), cudaMemcpyHostToDevice, stream_), "upload");
  }
  void download(std::vector<T>& h) const {
    assign_in_huge_pages(h, n_);
    if (n_) check(cudaMemcpyAsync(h.data(), p_, n_ * sizeof(T), cudaMemcpyDeviceToHost, stream_), "download");
  }

 private:
  T* p_ = nullptr;
  std::size_t n_ = 0;
  cudaStream_t stream_;
};

/// Device mirrors of a BatchResult's vectors, copied back in one place.
struct DeviceOutputs {
  cudaStream_t stream;
  std::vector<DeviceArray<double>> doubles;
  std::vector<std::vector<double>*> double_targets;
  std::vector<DeviceArray<long long>> longs;
  std::vector<std::vector<long long>*> long_targets;
  std::vector<DeviceArray<int>> ints;
  std::vector<std::vector<int>*> int_targets;
  std::vector<DeviceArray<double>> work;

  double* alloc(std::vector<double>& h, long long n) { return add(doubles, double_targets, h, n); }
  long long* alloc(std::vector<long long>& h, long long n) { return add(longs, long_targets, h, n); }
  int* alloc(std::vector<int>& h, long long n) { return add(ints, int_targets, h, n); }
  /// Device work space that is not copied back.
  double* scratch(long long n) {
    work.emplace_back(static_cast<std::size_t>(n), stream);
    return work.back().get();
  }

  void download() {
    for (std::size_t i = 0; i < doubles.size(); ++i) doubles[i].download(*double_targets[i]);
    for (std::size_t i = 0; i < longs.size(); ++i) longs[i].download(*long_targets[i]);
    for (std::size_t i = 0; i < ints.size(); ++i) ints[i].download(*int_targets[i]);
    check(cudaStreamSynchronize(stream), "download");
  }

 private:
  template <class T>
  T* add(std::vector<DeviceArray<T>>& arrays, std::vector<std::vector<T>*>& targets, std::vector<T>& h, long long n) {
    arrays.emplace_back(static_cast<std::size_t>(n), stream);
    targets.push_back(&h);
    return arrays.back().get();
  }
};

constexpr int threads_per_block = 128;
#ifndef ODEATLAS_CUDA_MIN_BLOCKS
#define ODEATLAS_CUDA_MIN_BLOCKS 4
#endif
/// Each batch kernel comes in two register budgets: as many registers as it wants (lowest
/// latency per step, for batches the GPU holds at once) and room for this many blocks per
/// multiprocessor (more warps to hide latency, some registers spilled, for larger batches).
constexpr int occupancy_min_blocks = ODEATLAS_CUDA_MIN_BLOCKS;

/// One thread per problem. With a queue (`next` not null), a thread that finishes takes the next
/// problem not yet started, so lanes whose problems end early (early stop, short transients,
/// failures) refill instead of idling until the block's slowest problem ends. Each thread's
/// observers live in shared memory (27-37 KB a block): their state, most of it unused by any
/// one job, would otherwise hold registers through the whole time loop (docs/performance.md).
template <class Method, class Model, int MinBlocks, Transient T>
__global__ void __launch_bounds__(threads_per_block, MinBlocks)
    batch_kernel(BatchView v, Protocol p, SolverSettings<Model::dimension> cfg, unsigned long long* next) {
  using Recorders = BatchObservers<Model>;
  __shared__ __align__(16) unsigned char observer_storage[threads_per_block * sizeof(Recorders)];
  Recorders& obs = reinterpret_cast<Recorders*>(observer_storage)[threadIdx.x];
  long long i = static_cast<long long>(blockIdx.x) * blockDim.x + threadIdx.x;
  const long long resident = static_cast<long long>(gridDim.x) * blockDim.x;
  while (i < v.count) {
    obs = Recorders{};
    solve_problem<Method, Model, T>(i, v, p, cfg, obs);
    if (!next) break;
    i = resident + static_cast<long long>(atomicAdd(next, 1ULL));
  }
}

template <class Method, class Model>
__global__ void trace_kernel(const double* params, const double* y0, Protocol p,
                             SolverSettings<Model::dimension> cfg, TraceRecorder<Model::dimension> rec,
                             long long* counters, long long* rows_produced, int* status) {
  if (blockIdx.x != 0 || threadIdx.x != 0) return;
  *status = static_cast<int>(trace_problem<Method, Model>(params, y0, p, cfg, rec, counters));
  *rows_produced = rec.count;
}

class CudaBackend final : public Backend {
 public:
  explicit CudaBackend(int device) : device_(device) {
    std::string why;
    if (!cuda_usable(&why)) throw std::runtime_error("CUDA backend unavailable: " + why);
    const int n = cuda_device_count();
    if (device < 0 || device >= n)
      throw std::runtime_error("CUDA backend: GPU " + std::to_string(device) + " requested, " + std::to_string(n) + " visible");
    check(cudaSetDevice(device_), "cudaSetDevice");
    check(cudaDeviceGetAttribute(&multiprocessors_, cudaDevAttrMultiProcessorCount, device_), "cudaDeviceGetAttribute");
    check(cudaDeviceGetAttribute(&shared_per_sm_, cudaDevAttrMaxSharedMemoryPerMultiprocessor, device_), "cudaDeviceGetAttribute");
    check(cudaDeviceGetAttribute(&reserved_shared_per_block_, cudaDevAttrReservedSharedMemoryPerBlock, device_),
          "cudaDeviceGetAttribute");
    check(cudaStreamCreateWithFlags(&stream_, cudaStreamNonBlocking), "cudaStreamCreate");
    schedule_ = static_cast<Schedule>(choice_from_environment("ODEATLAS_CUDA_SCHEDULE", {"grid", "queue"}, 1));
    variant_ = static_cast<Variant>(choice_from_environment("ODEATLAS_CUDA_VARIANT", {"auto", "latency", "occupancy"}, 0));
  }
  ~CudaBackend() override { cudaStreamDestroy(stream_); }
  CudaBackend(const CudaBackend&) = delete;
  CudaBackend& operator=(const CudaBackend&) = delete;
  std::string name() const override { return "cuda"; }

  void run(const BatchRequest& rq, BatchResult& r) override {
    check(cudaSetDevice(device_), "cudaSetDevice");
    dispatch(rq.model, rq.solver.method, rq.outputs.variational(), [&](auto method_tag, auto model_tag) {
      using Method = typename decltype(method_tag)::type;
      using Model = typename decltype(model_tag)::type;
      DeviceOutputs out{stream_};
      BatchView v = layout_batch<Model>(
          rq, r, [&](auto& vec, long long n) { return out.alloc(vec, n); }, [&](long long n) { return out.scratch(n); });
      std::vector<double> y0_storage, coefficient_storage;
      const std::vector<double>& y0_host = initial_states<Model>(rq, y0_storage);
      const std::vector<double>& coefficients = coefficient_rows<Model>(rq.params, rq.count, coefficient_storage);
      DeviceArray<double> y0(y0_host.size(), stream_), params(coefficients.size(), stream_),
          periods(rq.section_periods.size(), stream_);
      y0.upload(y0_host);
      params.upload(coefficients);
      periods.upload(rq.section_periods);
      v.y0 = y0.get();
      v.params = params.get();
      v.section_periods = rq.section_periods.empty() ? nullptr : periods.get();
      if (v.count > 0) {
        // The latency variant while the whole batch is resident at once, else the occupancy one.
        using Kernel = void (*)(BatchView, Protocol, SolverSettings<Model::dimension>, unsigned long long*);
        Kernel latency = nullptr, occupancy = nullptr;
        with_transient(v, [&](auto transient) {
          constexpr Transient T = decltype(transient)::value;
          latency = batch_kernel<Method, Model, 1, T>;
          occupancy = batch_kernel<Method, Model, occupancy_min_blocks, T>;
        });
        Kernel kernel = latency;
        long long resident = resident_blocks(kernel);
        if (variant_ == Variant::occupancy || (variant_ == Variant::automatic && v.count > resident * threads_per_block)) {
          kernel = occupancy;
          resident = resident_blocks(kernel);
        }
        long long blocks = (v.count + threads_per_block - 1) / threads_per_block;
        DeviceArray<unsigned long long> next(1, stream_);
        unsigned long long* queue = nullptr;
        if (schedule_ == Schedule::queue && blocks > resident) {
          blocks = resident;
          check(cudaMemsetAsync(next.get(), 0, sizeof(unsigned long long), stream_), "cudaMemsetAsync");
          queue = next.get();
        }
        // The counters are set up before the timing and started before the begin event: the
        // kernel's time holds neither (their range only has to enclose the kernel).
        std::optional<Fp64Counters> counters;
        if (rq.count_fp64) counters.emplace(device_);
        cudaEvent_t begin, end;
        check(cudaEventCreate(&begin), "cudaEventCreate");
        check(cudaEventCreate(&end), "cudaEventCreate");
        if (counters) counters->start();
        check(cudaEventRecord(begin, stream_), "cudaEventRecord");
        kernel<<<static_cast<unsigned>(blocks), threads_per_block, 0, stream_>>>(
            v, rq.protocol, make_settings<Model>(rq.solver), queue);
        check(cudaGetLastError(), "batch kernel launch");
        check(cudaEventRecord(end, stream_), "cudaEventRecord");
        check(cudaStreamSynchronize(stream_), "batch kernel");
        if (counters) {
          const Fp64Count count = counters->stop();
          r.fp64_operations = count.operations;
          r.fp64_pipe_utilisation = count.pipe_utilisation;
          r.fp64_unavailable = count.unavailable;
          r.fp64_peak_flops = fp64_peak_flops(device_);
        }
        float ms = 0;
        check(cudaEventElapsedTime(&ms, begin, end), "cudaEventElapsedTime");
        r.kernel_seconds = 1e-3 * ms;
        cudaEventDestroy(begin);
        cudaEventDestroy(end);
      }
      if (v.count == 0 && rq.count_fp64) r.fp64_unavailable = "empty batch: no kernel ran";
      out.download();
    });
  }

  TraceResult trace(const TraceRequest& rq) override {
    check(cudaSetDevice(device_), "cudaSetDevice");
    TraceResult out;
    dispatch(rq.model, rq.solver.method, [&](auto method_tag, auto model_tag) {
      using Method = typename decltype(method_tag)::type;
      using Model = typename decltype(model_tag)::type;
      constexpr int N = Model::dimension;
      std::vector<double> coefficient_storage;
      const std::vector<double>& coefficients = coefficient_rows<Model>(rq.params, 1, coefficient_storage);
      DeviceArray<double> params(coefficients.size(), stream_), y0(rq.y0.size(), stream_);
      params.upload(coefficients);
      y0.upload(rq.y0);
      DeviceArray<int> kinds(static_cast<std::size_t>(rq.max_rows), stream_);
      DeviceArray<double> rows(static_cast<std::size_t>(rq.max_rows * (N + 1)), stream_);
      DeviceArray<long long> counters(3, stream_), produced(1, stream_);
      DeviceArray<int> status(1, stream_);
      TraceRecorder<N> rec;
      rec.kinds = kinds.get();
      rec.rows = rows.get();
      rec.capacity = rq.max_rows;
      rec.steps = rq.steps;
      trace_kernel<Method, Model><<<1, 1, 0, stream_>>>(params.get(), y0.get(), rq.protocol, make_settings<Model>(rq.solver),
                                            rec, counters.get(), produced.get(), status.get());
      check(cudaGetLastError(), "trace kernel launch");
      check(cudaStreamSynchronize(stream_), "trace kernel");
      std::vector<long long> c, n;
      std::vector<int> st;
      counters.download(c);
      produced.download(n);
      status.download(st);
      kinds.download(out.kinds);
      rows.download(out.rows);
      check(cudaStreamSynchronize(stream_), "trace download");
      finish_trace(out, n[0], N, static_cast<Status>(st[0]), c.data());
    });
    return out;
  }

 private:
  /// Blocks of a kernel the whole GPU holds at once, worked out on the kernel's first batch. Its
  /// shared-memory carveout is set then to what those blocks need (their observers), so the rest
  /// of each multiprocessor's unified L1/shared memory stays L1 cache for the registers it spills.
  template <class Kernel>
  long long resident_blocks(Kernel kernel) {
    const void* key = reinterpret_cast<const void*>(kernel);
    if (const auto found = resident_.find(key); found != resident_.end()) return found->second;
    int per_sm = 0;
    check(cudaOccupancyMaxActiveBlocksPerMultiprocessor(&per_sm, kernel, threads_per_block, 0),
          "cudaOccupancyMaxActiveBlocksPerMultiprocessor");
    per_sm = per_sm > 0 ? per_sm : 1;
    cudaFuncAttributes attributes{};
    check(cudaFuncGetAttributes(&attributes, kernel), "cudaFuncGetAttributes");
    const long long needed = static_cast<long long>(per_sm) * (static_cast<long long>(attributes.sharedSizeBytes) + reserved_shared_per_block_);
    const int percent = shared_per_sm_ > 0 ? static_cast<int>(std::min(100LL, (100 * needed + shared_per_sm_ - 1) / shared_per_sm_)) : -1;
    check(cudaFuncSetAttribute(kernel, cudaFuncAttributePreferredSharedMemoryCarveout, percent),
          "cudaFuncSetAttribute(carveout)");
    return resident_[key] = static_cast<long long>(per_sm) * multiprocessors_;
  }

  /// How problems reach threads: a grid of one thread per problem, or resident threads taking
  /// problems from a queue (ODEATLAS_CUDA_SCHEDULE=grid|queue; docs/performance.md).
  enum class Schedule { grid, queue };  // in the order of choice_from_environment's names
  /// Which register budget runs (ODEATLAS_CUDA_VARIANT=auto|latency|occupancy).
  enum class Variant { automatic, latency, occupancy };  // likewise
  int device_;
  int multiprocessors_ = 0;
  int shared_per_sm_ = 0, reserved_shared_per_block_ = 0;  ///< bytes
  std::unordered_map<const void*, long long> resident_;    ///< resident_blocks of each kernel run so far
  cudaStream_t stream_ = nullptr;  ///< this backend's work: backends of one GPU (run's workers) overlap
  Schedule schedule_ = Schedule::queue;
  Variant variant_ = Variant::automatic;
};

}  // namespace

bool cuda_usable(std::string* why) {
  int count = 0;
  const cudaError_t e = cudaGetDeviceCount(&count);
  if (e != cudaSuccess) {
    if (why) *why = cudaGetErrorString(e);
    return false;
  }
  if (count == 0) {
    if (why) *why = "no CUDA device";
    return false;
  }
  return true;
}

int cuda_device_count() {
  int count = 0;
  return cudaGetDeviceCount(&count) == cudaSuccess ? count : 0;
}

std::unique_ptr<Backend> make_cuda_backend(int device) { return std::make_unique<CudaBackend>(device); }

}  // namespace odeatlas

// The CUDA backend: one thread per problem running the same kernels/ code as the CPU, state
// in registers, structure-of-arrays loads once at the start and stores once at the end; each
// backend works on its own stream, so several on one GPU overlap.
#include <cuda_runtime.h>

#include <algorithm>
#include <cstdlib>
#include <initializer_list>
#include <stdexcept>
#include <string>

#include "src/backends/backend.hpp"
#include "src/backends/cuda_context.hpp"
#include "src/backends/cuda_tile_ring.hpp"
#include "src/backends/model_entry.hpp"

namespace odeatlas {

void check_cuda(cudaError_t e, const char* what) {
  if (e != cudaSuccess) throw std::runtime_error(std::string("CUDA: ") + what + ": " + cudaGetErrorString(e));
}

long long CudaContext::resident_blocks(const void* kernel) {
  if (const auto found = resident_.find(kernel); found != resident_.end()) return found->second;
  int per_sm = 0;
  check_cuda(cudaOccupancyMaxActiveBlocksPerMultiprocessor(&per_sm, kernel, threads_per_block, 0),
             "cudaOccupancyMaxActiveBlocksPerMultiprocessor");
  per_sm = per_sm > 0 ? per_sm : 1;
  cudaFuncAttributes attributes{};
  check_cuda(cudaFuncGetAttributes(&attributes, kernel), "cudaFuncGetAttributes");
  const long long needed = static_cast<long long>(per_sm) * (static_cast<long long>(attributes.sharedSizeBytes) + reserved_shared_per_block);
  const int percent = shared_per_sm > 0 ? static_cast<int>(std::min(100LL, (100 * needed + shared_per_sm - 1) / shared_per_sm)) : -1;
  check_cuda(cudaFuncSetAttribute(kernel, cudaFuncAttributePreferredSharedMemoryCarveout, percent),
             "cudaFuncSetAttribute(carveout)");
  return resident_[kernel] = static_cast<long long>(per_sm) * multiprocessors;
}

namespace {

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

/// One GPU: each model's kernels are in its own unit (src/backends/cuda_model_runs.cuh); this
/// class holds the GPU's state and calls the model's entry for the request's key.
class CudaBackend final : public Backend {
 public:
  CudaBackend(int device, int kernel_tiles) {
    std::string why;
    if (!cuda_usable(&why)) throw std::runtime_error("CUDA backend unavailable: " + why);
    const int n = cuda_device_count();
    if (device < 0 || device >= n)
      throw std::runtime_error("CUDA backend: GPU " + std::to_string(device) + " requested, " + std::to_string(n) + " visible");
    ctx_.device = device;
    check_cuda(cudaSetDevice(device), "cudaSetDevice");
    check_cuda(cudaDeviceGetAttribute(&ctx_.multiprocessors, cudaDevAttrMultiProcessorCount, device), "cudaDeviceGetAttribute");
    check_cuda(cudaDeviceGetAttribute(&ctx_.shared_per_sm, cudaDevAttrMaxSharedMemoryPerMultiprocessor, device),
               "cudaDeviceGetAttribute");
    check_cuda(cudaDeviceGetAttribute(&ctx_.reserved_shared_per_block, cudaDevAttrReservedSharedMemoryPerBlock, device),
               "cudaDeviceGetAttribute");
    check_cuda(cudaStreamCreateWithFlags(&ctx_.stream, cudaStreamNonBlocking), "cudaStreamCreate");
    ctx_.schedule = static_cast<CudaContext::Schedule>(choice_from_environment("ODEATLAS_CUDA_SCHEDULE", {"grid", "queue"}, 1));
    ctx_.variant = static_cast<CudaContext::Variant>(
        choice_from_environment("ODEATLAS_CUDA_VARIANT", {"auto", "latency", "occupancy"}, 0));
    ctx_.kernel_tiles = kernel_tiles;
  }
  ~CudaBackend() override { cudaStreamDestroy(ctx_.stream); }
  CudaBackend(const CudaBackend&) = delete;
  CudaBackend& operator=(const CudaBackend&) = delete;
  std::string name() const override { return "cuda"; }

  void run(const BatchRequest& rq, BatchResult& r) override {
    const ModelEntry& e = model_entry(rq.model);
    batch_entry(e, e.cuda_batch, rq)(rq, r, ctx_);
  }

  void run_stream(BatchStream& stream) override {
    // One tile has no tail for the next tiles to overlap: the ring would only add its set-up
    // (on an H100 the valve's one tile: 0.22 s of scan against 0.125 s, docs/performance.md);
    // and a slot's range word holds tiles up to 2^24 - 1 problems.
    if (ctx_.kernel_tiles <= 0 || stream.batch_count() <= 1 ||
        !ring_range_fits(stream.batch_count() * stream.largest_batch(), stream.largest_batch()))
      return Backend::run_stream(stream);
    BatchRequest first;
    long long tag = 0;
    if (!stream.next(first, tag)) return;
    const ModelEntry& e = model_entry(first.model);
    batch_entry(e, e.cuda_stream, first)(first, tag, stream, ctx_);
  }

  TraceResult trace(const TraceRequest& rq) override {
    const ModelEntry& e = model_entry(rq.model);
    TraceResult out;
    trace_entry(e, e.cuda_trace, rq.solver.method)(rq, out, ctx_);
    return out;
  }

 private:
  CudaContext ctx_;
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

std::unique_ptr<Backend> make_cuda_backend(int device, int kernel_tiles) {
  return std::make_unique<CudaBackend>(device, kernel_tiles);
}

}  // namespace odeatlas

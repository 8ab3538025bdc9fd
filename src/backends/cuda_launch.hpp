// The CUDA backend's host side for one model: lays a batch (or a trace) out on the device,
// chooses the register budget and the schedule, launches and times the kernel, and copies the
// results back. Host code only (g++ compiles it too): the kernels come from `Kernels`, the
// addresses of cuda_kernels.cuh's templates that nvcc compiled into odeatlas (a built-in model,
// cuda_model_runs.cuh), or the same templates compiled by NVRTC for a model compiled at run time
// (src/runtime/cuda_runtime_entries.hpp) — the runtime API launches either.
#pragma once

#include <cuda_runtime.h>

#include <optional>

#include "src/backends/batch_setup.hpp"
#include "src/backends/cuda_block.hpp"
#include "src/backends/cuda_context.hpp"
#include "src/backends/cuda_memory.hpp"
#include "src/backends/fp64_counters.hpp"
#include "src/backends/model_entry.hpp"

namespace odeatlas {

/// A batch kernel in its two register budgets (cuda_block.hpp), as the runtime API takes them.
/// (`Kernels::ring` gives its tile-ring form, cuda_tile_stream.hpp.)
struct BatchKernels {
  const void* latency = nullptr;
  const void* occupancy = nullptr;
};

/// The register budget that runs `count` problems (the latency variant while they are all
/// resident at once, else the occupancy one; ctx.variant may choose), and its resident blocks.
inline const void* budget_for(const BatchKernels& pair, long long count, CudaContext& ctx, long long& resident) {
  const void* kernel = pair.latency;
  resident = ctx.resident_blocks(kernel);
  using Variant = CudaContext::Variant;
  if (ctx.variant == Variant::occupancy || (ctx.variant == Variant::automatic && count > resident * threads_per_block)) {
    kernel = pair.occupancy;
    resident = ctx.resident_blocks(kernel);
  }
  return kernel;
}

template <class Method, class Model, class Kernels>
void cuda_batch_with(const Kernels& kernels, const BatchRequest& rq, BatchResult& r, CudaContext& ctx) {
  check_cuda(cudaSetDevice(ctx.device), "cudaSetDevice");
  DeviceOutputs out{ctx.stream};
  BatchView v = layout_batch<Model>(
      rq, r, [&](auto& vec, long long n) { return out.alloc(vec, n); }, [&](long long n) { return out.scratch(n); });
  std::vector<double> y0_storage, coefficient_storage;
  const std::vector<double>& y0_host = initial_states<Model>(rq, y0_storage);
  const std::vector<double>& coefficients = coefficient_rows<Model>(rq.params, rq.count, coefficient_storage);
  DeviceArray<double> y0(y0_host.size(), ctx.stream), params(coefficients.size(), ctx.stream),
      periods(rq.section_periods.size(), ctx.stream);
  y0.upload(y0_host);
  params.upload(coefficients);
  periods.upload(rq.section_periods);
  v.y0 = y0.get();
  v.params = params.get();
  v.section_periods = rq.section_periods.empty() ? nullptr : periods.get();
  if (v.count > 0) {
    // The latency variant while the whole batch is resident at once, else the occupancy one.
    const Transient transient = v.convergence ? Transient::early_stop : Transient::fixed;
    long long resident = 0;
    const void* kernel = budget_for(kernels.batch(transient, ctx.device), v.count, ctx, resident);
    long long blocks = (v.count + threads_per_block - 1) / threads_per_block;
    DeviceArray<unsigned long long> next(1, ctx.stream);
    unsigned long long* queue = nullptr;
    if (ctx.schedule == CudaContext::Schedule::queue && blocks > resident) {
      blocks = resident;
      check_cuda(cudaMemsetAsync(next.get(), 0, sizeof(unsigned long long), ctx.stream), "cudaMemsetAsync");
      queue = next.get();
    }
    // The counters are set up before the timing and started before the begin event: the
    // kernel's time holds neither (their range only has to enclose the kernel).
    std::optional<Fp64Counters> counters;
    if (rq.count_fp64) counters.emplace(ctx.device);
    cudaEvent_t begin, end;
    check_cuda(cudaEventCreate(&begin), "cudaEventCreate");
    check_cuda(cudaEventCreate(&end), "cudaEventCreate");
    if (counters) counters->start();
    check_cuda(cudaEventRecord(begin, ctx.stream), "cudaEventRecord");
    Protocol protocol = rq.protocol;
    SolverSettings<Model::dimension> settings = batch_settings<Model>(rq);
    void* arguments[] = {&v, &protocol, &settings, &queue};
    check_cuda(cudaLaunchKernel(kernel, dim3(static_cast<unsigned>(blocks)), dim3(threads_per_block), arguments, 0, ctx.stream),
               "batch kernel launch");
    check_cuda(cudaEventRecord(end, ctx.stream), "cudaEventRecord");
    check_cuda(cudaStreamSynchronize(ctx.stream), "batch kernel");
    if (counters) {
      const Fp64Count count = counters->stop();
      r.fp64_operations = count.operations;
      r.fp64_pipe_utilisation = count.pipe_utilisation;
      r.fp64_unavailable = count.unavailable;
      r.fp64_peak_flops = fp64_peak_flops(ctx.device);
    }
    float ms = 0;
    check_cuda(cudaEventElapsedTime(&ms, begin, end), "cudaEventElapsedTime");
    r.kernel_seconds = 1e-3 * ms;
    cudaEventDestroy(begin);
    cudaEventDestroy(end);
  }
  if (v.count == 0 && rq.count_fp64) r.fp64_unavailable = "empty batch: no kernel ran";
  out.download();
}

template <class Method, class Model, class Kernels>
void cuda_trace_with(const Kernels& kernels, const TraceRequest& rq, TraceResult& out, CudaContext& ctx) {
  check_cuda(cudaSetDevice(ctx.device), "cudaSetDevice");
  constexpr int N = Model::dimension;
  const cudaStream_t stream = ctx.stream;
  std::vector<double> coefficient_storage;
  const std::vector<double>& coefficients = coefficient_rows<Model>(rq.params, 1, coefficient_storage);
  DeviceArray<double> params(coefficients.size(), stream), y0(rq.y0.size(), stream);
  params.upload(coefficients);
  y0.upload(rq.y0);
  DeviceArray<int> kinds(static_cast<std::size_t>(rq.max_rows), stream);
  DeviceArray<double> rows(static_cast<std::size_t>(rq.max_rows * (N + 1)), stream);
  DeviceArray<long long> counters(3, stream), produced(1, stream);
  DeviceArray<int> status(1, stream);
  TraceRecorder<N> rec;
  rec.kinds = kinds.get();
  rec.rows = rows.get();
  rec.capacity = rq.max_rows;
  rec.steps = rq.steps;
  const double* params_on_device = params.get();
  const double* y0_on_device = y0.get();
  Protocol protocol = rq.protocol;
  SolverSettings<N> settings = make_settings<Model>(rq.solver);
  long long* counters_on_device = counters.get();
  long long* produced_on_device = produced.get();
  int* status_on_device = status.get();
  void* arguments[] = {&params_on_device, &y0_on_device, &protocol, &settings, &rec,
                       &counters_on_device, &produced_on_device, &status_on_device};
  check_cuda(cudaLaunchKernel(kernels.trace(ctx.device), dim3(1), dim3(1), arguments, 0, stream), "trace kernel launch");
  check_cuda(cudaStreamSynchronize(stream), "trace kernel");
  std::vector<long long> c, n;
  std::vector<int> st;
  counters.download(c);
  produced.download(n);
  status.download(st);
  kinds.download(out.kinds);
  rows.download(out.rows);
  check_cuda(cudaStreamSynchronize(stream), "trace download");
  finish_trace(out, n[0], N, static_cast<Status>(st[0]), c.data());
}

}  // namespace odeatlas

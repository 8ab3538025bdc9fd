// The CUDA backend's entry points for one model: its batch kernels (each method, plain and
// variational, fixed or early-stop transient, two register budgets) and trace kernels, and the
// host code that launches them. Included by the model's generated CUDA unit only, so each
// model's kernels are compiled in a unit of their own.
#pragma once

#include <cuda_runtime.h>

#include <optional>

#include "src/backends/cuda_context.hpp"
#include "src/backends/cuda_memory.hpp"
#include "src/backends/batch_setup.hpp"
#include "src/backends/entry_tables.hpp"
#include "src/backends/fp64_counters.hpp"
#include "src/backends/model_entry.hpp"

namespace odeatlas {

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

template <class Method, class Model>
void cuda_batch(const BatchRequest& rq, BatchResult& r, CudaContext& ctx) {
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
    using Kernel = void (*)(BatchView, Protocol, SolverSettings<Model::dimension>, unsigned long long*);
    Kernel latency = nullptr, occupancy = nullptr;
    with_transient(v, [&](auto transient) {
      constexpr Transient T = decltype(transient)::value;
      latency = batch_kernel<Method, Model, 1, T>;
      occupancy = batch_kernel<Method, Model, occupancy_min_blocks, T>;
    });
    Kernel kernel = latency;
    long long resident = ctx.resident_blocks(reinterpret_cast<const void*>(kernel));
    using Variant = CudaContext::Variant;
    if (ctx.variant == Variant::occupancy ||
        (ctx.variant == Variant::automatic && v.count > resident * threads_per_block)) {
      kernel = occupancy;
      resident = ctx.resident_blocks(reinterpret_cast<const void*>(kernel));
    }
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
    kernel<<<static_cast<unsigned>(blocks), threads_per_block, 0, ctx.stream>>>(v, rq.protocol, make_settings<Model>(rq.solver),
                                                                               queue);
    check_cuda(cudaGetLastError(), "batch kernel launch");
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

template <class Method, class Model>
void cuda_trace(const TraceRequest& rq, TraceResult& out, CudaContext& ctx) {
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
  trace_kernel<Method, Model><<<1, 1, 0, stream>>>(params.get(), y0.get(), rq.protocol, make_settings<Model>(rq.solver), rec,
                                                   counters.get(), produced.get(), status.get());
  check_cuda(cudaGetLastError(), "trace kernel launch");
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

/// The model's CUDA entries (entry_tables.hpp).
template <class Model>
void add_cuda_entries(ModelEntry& e) {
  fill_entries<Model>(
      e.cuda_batch, e.cuda_trace,
      [](auto method, auto model) { return &cuda_batch<typename decltype(method)::type, typename decltype(model)::type>; },
      [](auto method, auto model) { return &cuda_trace<typename decltype(method)::type, typename decltype(model)::type>; });
}

}  // namespace odeatlas

// A model's CUDA entries (entry_tables.hpp) for kernels from any source: `Kernels<Method, Model>`
// names each batch and trace kernel (CompiledKernels: nvcc's, for a built-in model;
// LoadedKernels: NVRTC's, for a model compiled at run time), and cuda_launch.hpp launches them.
#pragma once

#include "src/backends/cuda_launch.hpp"
#include "src/backends/cuda_tile_stream.hpp"
#include "src/backends/entry_tables.hpp"

namespace odeatlas {

template <template <class, class> class Kernels, class Method, class Model>
void cuda_batch(const BatchRequest& rq, BatchResult& r, CudaContext& ctx) {
  cuda_batch_with<Method, Model>(Kernels<Method, Model>{}, rq, r, ctx);
}

template <template <class, class> class Kernels, class Method, class Model>
void cuda_stream(BatchRequest& first, long long first_tag, BatchStream& stream, CudaContext& ctx) {
  cuda_stream_with<Method, Model>(Kernels<Method, Model>{}, first, first_tag, stream, ctx);
}

template <template <class, class> class Kernels, class Method, class Model>
void cuda_trace(const TraceRequest& rq, TraceResult& out, CudaContext& ctx) {
  cuda_trace_with<Method, Model>(Kernels<Method, Model>{}, rq, out, ctx);
}

template <template <class, class> class Kernels, class Model>
void fill_cuda_entries(ModelEntry& e) {
  fill_entries<Model>(
      e.cuda_batch, e.cuda_trace,
      [](auto method, auto model) { return &cuda_batch<Kernels, typename decltype(method)::type, typename decltype(model)::type>; },
      [](auto method, auto model) { return &cuda_trace<Kernels, typename decltype(method)::type, typename decltype(model)::type>; });
  fill_batch_entries<Model>(e.cuda_stream, [](auto method, auto model) {
    return &cuda_stream<Kernels, typename decltype(method)::type, typename decltype(model)::type>;
  });
}

}  // namespace odeatlas

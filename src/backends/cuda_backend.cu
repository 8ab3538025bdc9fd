// The CUDA backend: one thread per problem running the same kernels/ code as the CPU, state
// in registers, structure-of-arrays loads once at the start and stores once at the end.
#include <cuda_runtime.h>

#include <stdexcept>
#include <string>

#include "src/backends/backend.hpp"
#include "src/backends/dispatch.hpp"

namespace odeatlas {
namespace {

void check(cudaError_t e, const char* what) {
  if (e != cudaSuccess) throw std::runtime_error(std::string("CUDA: ") + what + ": " + cudaGetErrorString(e));
}

/// Owns one device allocation.
template <class T>
class DeviceArray {
 public:
  DeviceArray() = default;
  explicit DeviceArray(std::size_t n) : n_(n) {
    if (n) check(cudaMalloc(reinterpret_cast<void**>(&p_), n * sizeof(T)), "cudaMalloc");
  }
  DeviceArray(const DeviceArray&) = delete;
  DeviceArray& operator=(const DeviceArray&) = delete;
  DeviceArray(DeviceArray&& o) noexcept : p_(o.p_), n_(o.n_) { o.p_ = nullptr; o.n_ = 0; }
  ~DeviceArray() { if (p_) cudaFree(p_); }
  T* get() const { return p_; }
  void upload(const std::vector<T>& h) {
    if (n_) check(cudaMemcpy(p_, h.data(), n_ * sizeof(T), cudaMemcpyHostToDevice), "upload");
  }
  void download(std::vector<T>& h) const {
    h.resize(n_);
    if (n_) check(cudaMemcpy(h.data(), p_, n_ * sizeof(T), cudaMemcpyDeviceToHost), "download");
  }

 private:
  T* p_ = nullptr;
  std::size_t n_ = 0;
};

/// Device mirrors of a BatchResult's vectors, copied back in one place.
struct DeviceOutputs {
  std::vector<DeviceArray<double>> doubles;
  std::vector<std::vector<double>*> double_targets;
  std::vector<DeviceArray<long long>> longs;
  std::vector<std::vector<long long>*> long_targets;
  std::vector<DeviceArray<int>> ints;
  std::vector<std::vector<int>*> int_targets;

  double* alloc(std::vector<double>& h, long long n) { return add(doubles, double_targets, h, n); }
  long long* alloc(std::vector<long long>& h, long long n) { return add(longs, long_targets, h, n); }
  int* alloc(std::vector<int>& h, long long n) { return add(ints, int_targets, h, n); }

  void download() {
    for (std::size_t i = 0; i < doubles.size(); ++i) doubles[i].download(*double_targets[i]);
    for (std::size_t i = 0; i < longs.size(); ++i) longs[i].download(*long_targets[i]);
    for (std::size_t i = 0; i < ints.size(); ++i) ints[i].download(*int_targets[i]);
  }

 private:
  template <class T>
  static T* add(std::vector<DeviceArray<T>>& arrays, std::vector<std::vector<T>*>& targets,
                std::vector<T>& h, long long n) {
    arrays.emplace_back(static_cast<std::size_t>(n));
    targets.push_back(&h);
    return arrays.back().get();
  }
};

template <class Method, class Model>
__global__ void batch_kernel(BatchView v, Protocol p, SolverSettings<Model::dimension> cfg) {
  const long long i = static_cast<long long>(blockIdx.x) * blockDim.x + threadIdx.x;
  if (i < v.count) solve_problem<Method, Model>(i, v, p, cfg);
}

template <class Method, class Model>
__global__ void trace_kernel(const double* params, const double* y0, Protocol p,
                             SolverSettings<Model::dimension> cfg, TraceRecorder<Model::dimension> rec,
                             long long* counters, long long* rows_produced, int* status) {
  if (blockIdx.x != 0 || threadIdx.x != 0) return;
  *status = static_cast<int>(trace_problem<Method, Model>(params, y0, p, cfg, rec, counters));
  *rows_produced = rec.count;
}

constexpr int threads_per_block = 128;

class CudaBackend final : public Backend {
 public:
  explicit CudaBackend(int device) : device_(device) {
    std::string why;
    if (!cuda_usable(&why)) throw std::runtime_error("CUDA backend unavailable: " + why);
    const int n = cuda_device_count();
    if (device < 0 || device >= n)
      throw std::runtime_error("CUDA backend: GPU " + std::to_string(device) + " requested, " + std::to_string(n) + " visible");
    check(cudaSetDevice(device_), "cudaSetDevice");
  }
  std::string name() const override { return "cuda"; }

  void run(const BatchRequest& rq, BatchResult& r) override {
    check(cudaSetDevice(device_), "cudaSetDevice");
    dispatch(rq.model, rq.solver.method, rq.record_lyapunov, [&](auto method_tag, auto model_tag) {
      using Method = typename decltype(method_tag)::type;
      using Model = typename decltype(model_tag)::type;
      DeviceOutputs out;
      BatchView v = layout_batch<Model>(rq, r, [&](auto& vec, long long n) { return out.alloc(vec, n); });
      const std::vector<double> y0_host = initial_states<Model>(rq);
      const std::vector<double> coefficients = coefficient_rows<Model>(rq.params, rq.count);
      DeviceArray<double> y0(y0_host.size()), params(coefficients.size()), periods(rq.section_periods.size());
      y0.upload(y0_host);
      params.upload(coefficients);
      periods.upload(rq.section_periods);
      v.y0 = y0.get();
      v.params = params.get();
      v.section_periods = rq.section_periods.empty() ? nullptr : periods.get();
      if (v.count > 0) {
        const long long blocks = (v.count + threads_per_block - 1) / threads_per_block;
        cudaEvent_t begin, end;
        check(cudaEventCreate(&begin), "cudaEventCreate");
        check(cudaEventCreate(&end), "cudaEventCreate");
        check(cudaEventRecord(begin), "cudaEventRecord");
        batch_kernel<Method, Model><<<static_cast<unsigned>(blocks), threads_per_block>>>(
            v, rq.protocol, make_settings<Model::dimension>(rq.solver));
        check(cudaGetLastError(), "batch kernel launch");
        check(cudaEventRecord(end), "cudaEventRecord");
        check(cudaDeviceSynchronize(), "batch kernel");
        float ms = 0;
        check(cudaEventElapsedTime(&ms, begin, end), "cudaEventElapsedTime");
        r.kernel_seconds = 1e-3 * ms;
        cudaEventDestroy(begin);
        cudaEventDestroy(end);
      }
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
      const std::vector<double> coefficients = coefficient_rows<Model>(rq.params, 1);
      DeviceArray<double> params(coefficients.size()), y0(rq.y0.size());
      params.upload(coefficients);
      y0.upload(rq.y0);
      DeviceArray<int> kinds(static_cast<std::size_t>(rq.max_rows));
      DeviceArray<double> rows(static_cast<std::size_t>(rq.max_rows * (N + 1)));
      DeviceArray<long long> counters(3), produced(1);
      DeviceArray<int> status(1);
      TraceRecorder<N> rec;
      rec.kinds = kinds.get();
      rec.rows = rows.get();
      rec.capacity = rq.max_rows;
      rec.steps = rq.steps;
      trace_kernel<Method, Model><<<1, 1>>>(params.get(), y0.get(), rq.protocol, make_settings<N>(rq.solver),
                                            rec, counters.get(), produced.get(), status.get());
      check(cudaGetLastError(), "trace kernel launch");
      check(cudaDeviceSynchronize(), "trace kernel");
      std::vector<long long> c, n;
      std::vector<int> st;
      counters.download(c);
      produced.download(n);
      status.download(st);
      kinds.download(out.kinds);
      rows.download(out.rows);
      finish_trace(out, n[0], N, static_cast<Status>(st[0]), c.data());
    });
    return out;
  }

 private:
  int device_;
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

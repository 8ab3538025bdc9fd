// Device memory of the CUDA backend: one allocation ordered on a stream, and the device mirrors
// of a BatchResult's outputs copied back in one place.
#pragma once

#include <cuda_runtime.h>

#include <vector>

#include "src/backends/cuda_context.hpp"
#include "src/util/huge_pages.hpp"

namespace odeatlas {

/// Owns one device allocation, ordered on a stream (cudaMallocAsync: freeing does not wait for
/// the work of other streams, so several tiles can be in flight on one GPU).
template <class T>
class DeviceArray {
 public:
  DeviceArray(std::size_t n, cudaStream_t stream) : n_(n), stream_(stream) {
    if (n) check_cuda(cudaMallocAsync(reinterpret_cast<void**>(&p_), n * sizeof(T), stream_), "cudaMallocAsync");
  }
  DeviceArray(const DeviceArray&) = delete;
  DeviceArray& operator=(const DeviceArray&) = delete;
  DeviceArray(DeviceArray&& o) noexcept : p_(o.p_), n_(o.n_), stream_(o.stream_) { o.p_ = nullptr; o.n_ = 0; }
  ~DeviceArray() { if (p_) cudaFreeAsync(p_, stream_); }
  T* get() const { return p_; }
  /// Copies on the stream; the host vector must live until the stream is synchronised.
  void upload(const std::vector<T>& h) {
    if (n_) check_cuda(cudaMemcpyAsync(p_, h.data(), n_ * sizeof(T), cudaMemcpyHostToDevice, stream_), "upload");
  }
  void download(std::vector<T>& h) const {
    assign_in_huge_pages(h, n_);
    if (n_) check_cuda(cudaMemcpyAsync(h.data(), p_, n_ * sizeof(T), cudaMemcpyDeviceToHost, stream_), "download");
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
    check_cuda(cudaStreamSynchronize(stream), "download");
  }

 private:
  template <class T>
  T* add(std::vector<DeviceArray<T>>& arrays, std::vector<std::vector<T>*>& targets, std::vector<T>& h, long long n) {
    arrays.emplace_back(static_cast<std::size_t>(n), stream);
    targets.push_back(&h);
    return arrays.back().get();
  }
};

}  // namespace odeatlas

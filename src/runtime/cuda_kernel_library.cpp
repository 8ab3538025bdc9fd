// Loading a run-time model's kernels (see cuda_kernel_library.hpp).
#include "src/runtime/cuda_kernel_library.hpp"

#include <cuda_runtime.h>
#include <spdlog/spdlog.h>

#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "src/backends/cuda_context.hpp"
#include "src/runtime/cuda_kernel_compiler.hpp"

namespace odeatlas {

namespace {

class KernelLibrary : public CudaKernelSource {
 public:
  KernelLibrary(ModelSource source, std::string key) : source_(std::move(source)), key_(std::move(key)) {}

  std::vector<const void*> kernels(int device, const std::vector<std::string>& expressions) override {
    int major = 0, minor = 0;
    check_cuda(cudaDeviceGetAttribute(&major, cudaDevAttrComputeCapabilityMajor, device), "cudaDeviceGetAttribute");
    check_cuda(cudaDeviceGetAttribute(&minor, cudaDevAttrComputeCapabilityMinor, device), "cudaDeviceGetAttribute");
    const int arch = 10 * major + minor;
    const std::lock_guard<std::mutex> lock(guard_);
    std::vector<const void*> out;
    std::vector<std::string> missing;
    for (const std::string& e : expressions)
      if (!loaded_.count({arch, e})) missing.push_back(e);
    if (!missing.empty()) {
      const CudaKernelObject k = cuda_kernels(source_, key_, arch, missing);
      if (k.built)
        spdlog::info("CUDA kernels of {} compiled for sm_{} in {:.1f} s (NVRTC; {} kernels)", source_.origin, arch, k.seconds,
                     missing.size());
      cudaLibrary_t library = nullptr;
      check_cuda(cudaLibraryLoadData(&library, k.cubin.data(), nullptr, nullptr, 0, nullptr, nullptr, 0), "cudaLibraryLoadData");
      for (std::size_t i = 0; i < missing.size(); ++i) {
        cudaKernel_t kernel = nullptr;
        check_cuda(cudaLibraryGetKernel(&kernel, library, k.lowered[i].c_str()), "cudaLibraryGetKernel");
        loaded_[{arch, missing[i]}] = reinterpret_cast<const void*>(kernel);
      }
    }
    for (const std::string& e : expressions) out.push_back(loaded_.at({arch, e}));
    return out;
  }

 private:
  ModelSource source_;
  std::string key_;
  std::mutex guard_;
  std::map<std::pair<int, std::string>, const void*> loaded_;
};

}  // namespace

CudaKernelSource* cuda_kernel_source(const ModelSource& source, const std::string& model_key) {
  static std::deque<std::unique_ptr<KernelLibrary>> kept;
  static std::mutex guard;
  const std::lock_guard<std::mutex> lock(guard);
  kept.push_back(std::make_unique<KernelLibrary>(source, model_key));
  return kept.back().get();
}

}  // namespace odeatlas

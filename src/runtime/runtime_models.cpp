// Loading run-time models (see runtime_models.hpp).
#include "src/runtime/runtime_models.hpp"

#include <dlfcn.h>
#include <spdlog/spdlog.h>

#include <chrono>

#include "src/backends/model_entry.hpp"
#include "src/runtime/model_compiler.hpp"
#if defined(ODEATLAS_HAVE_CUDA)
#include "src/runtime/cuda_kernel_library.hpp"
#endif
#include "src/runtime/object_cache.hpp"
#include "src/runtime/toolchain.hpp"
#include "src/util/build_info.hpp"
#include "src/util/errors.hpp"
#include "src/util/hash.hpp"

namespace odeatlas {

namespace {

/// In a build with CUDA, the model's CUDA entries, its kernels compiled by NVRTC when first used.
void add_cuda_entries(void* handle, const ModelSource& src, const std::string& key, ModelEntry& e) {
#if defined(ODEATLAS_HAVE_CUDA)
  using Fill = void (*)(ModelEntry*, CudaKernelSource*);
  if (const Fill fill = reinterpret_cast<Fill>(dlsym(handle, runtime_cuda_symbol))) fill(&e, cuda_kernel_source(src, key));
#else
  (void)handle, (void)src, (void)key, (void)e;
#endif
}

}  // namespace

std::string runtime_model_key(const ModelSource& src) {
  const Toolchain t = runtime_toolchain();
  // Everything that decides the object: the source, its type, the compiler and flags, the
  // headers, and this odeatlas.
  return fnv1a_hex(src.text + "\n" + model_type(src) + "\n" + t.description() + "\n" + t.include_dir + "\n" + version_string());
}

const ModelInfo& load_runtime_model(const ModelSource& src) {
  const std::string type = model_type(src);
  const Toolchain t = runtime_toolchain();
  const std::string key = runtime_model_key(src);
  for (const ModelEntry& e : runtime_model_entries())
    if (e.info.name.size() > key.size() && e.info.name.compare(e.info.name.size() - key.size(), key.size(), key) == 0)
      return e.info;
  const auto start = std::chrono::steady_clock::now();
  bool built = false;
  const std::string object = cached_file(key, ".so", [&](const std::string& out) { compile_model(src, type, t, out); }, built);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  void* handle = dlopen(object.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) throw InputError(src.origin + ": cannot load its compiled model " + object + ": " + dlerror());
  using Fill = void (*)(ModelEntry*);
  const Fill fill = reinterpret_cast<Fill>(dlsym(handle, runtime_model_symbol));
  if (!fill) throw InputError(object + ": not a compiled odeatlas model (no " + runtime_model_symbol + ")");
  ModelEntry e;
  fill(&e);
  add_cuda_entries(handle, src, key, e);
  const std::string name = e.info.name;
  e.info.name += "@" + key;
  e.info.origin = src.origin;
  if (built)
    spdlog::info("model {} ({}) compiled in {:.1f} s into {} (headers of {})", name, src.origin, seconds, object, t.include_dir);
  else
    spdlog::info("model {} ({}) from the cache, {}", name, src.origin, object);
  return register_model_entry(std::move(e)).info;
}

}  // namespace odeatlas

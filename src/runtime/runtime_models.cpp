// Loading run-time models (see runtime_models.hpp).
#include "src/runtime/runtime_models.hpp"

#include <dlfcn.h>
#include <spdlog/spdlog.h>

#include <chrono>

#include "src/backends/model_entry.hpp"
#include "src/runtime/model_compiler.hpp"
#include "src/runtime/object_cache.hpp"
#include "src/runtime/toolchain.hpp"
#include "src/util/build_info.hpp"
#include "src/util/errors.hpp"
#include "src/util/hash.hpp"

namespace odeatlas {

const ModelInfo& load_runtime_model(const ModelSource& src) {
  const std::string type = model_type(src);
  const Toolchain t = runtime_toolchain();
  // Everything that decides the object: the source, its type, the compiler and flags, the
  // headers, and this odeatlas.
  const std::string key =
      fnv1a_hex(src.text + "\n" + type + "\n" + t.description() + "\n" + t.include_dir + "\n" + version_string());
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

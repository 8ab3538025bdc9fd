// Chooses a backend by name.
#include <spdlog/spdlog.h>

#include <stdexcept>

#include "src/backends/backend.hpp"
#include "src/backends/model_entry.hpp"
#include "src/util/errors.hpp"

namespace odeatlas {

void require_cuda() {
  std::string why;
  if (!cuda_usable(&why)) throw InputError("--backend cuda: " + why);
}

std::unique_ptr<Backend> make_backend(const std::string& name) {
  if (name == "cpu") return make_cpu_backend();
  if (name == "cuda") {
    require_cuda();
    return make_cuda_backend();
  }
  if (name == "auto") return cuda_usable() ? make_cuda_backend() : make_cpu_backend();
  throw std::invalid_argument("unknown backend '" + name + "' (known: auto, cpu, cuda)");
}

std::string backend_for_model(const std::string& wanted, const std::string& model) {
  const ModelEntry& e = model_entry(model);
  bool cuda = false;
  for (const auto& kinds : e.cuda_batch) cuda = cuda || kinds[0] != nullptr;
  const bool runtime = !e.info.origin.empty();  // a built-in's kernels are the build's business
  if (cuda || !runtime || wanted == "cpu") return wanted;
  if (wanted == "cuda")
    throw InputError("model " + model_display_name(e.info.name) +
                     " was compiled at run time for the CPU; it has no CUDA kernels yet (choose --backend cpu or auto)");
  spdlog::info("model {} runs on the CPU (compiled at run time for the CPU alone)", model_display_name(e.info.name));
  return "cpu";
}

void finish_trace(TraceResult& out, long long rows_produced, int dimension, Status status,
                  const long long counters[3]) {
  const long long kept = rows_produced < static_cast<long long>(out.kinds.size())
                             ? rows_produced
                             : static_cast<long long>(out.kinds.size());
  out.rows_produced = rows_produced;
  out.kinds.resize(static_cast<std::size_t>(kept));
  out.rows.resize(static_cast<std::size_t>(kept * (dimension + 1)));
  out.status = static_cast<int>(status);
  out.accepted = counters[0];
  out.rejected = counters[1];
  out.rhs_evaluations = counters[2];
}

}  // namespace odeatlas

// `odeatlas models`: the registered models, their parameters and events.
#include "src/cli/models_command.hpp"

#include <fmt/format.h>

#include <fstream>
#include <sstream>

#include "src/job/job_parser.hpp"
#include "src/model_catalog.hpp"
#include "src/runtime/runtime_models.hpp"
#if defined(ODEATLAS_HAVE_CUDA)
#include "src/runtime/cuda_kernel_compiler.hpp"
#include "src/runtime/nvrtc_compiler.hpp"
#endif
#include "src/runtime/toolchain.hpp"
#include "src/util/errors.hpp"

namespace odeatlas {

namespace {

/// The source of the job's model: a run-time model's as the job keeps it, a built-in's header.
std::string model_source_of(const Job& job) {
  if (!job.model_source.empty()) return job.model_source;
  const std::string header = runtime_toolchain().include_dir + "/models/" + job.model + ".hpp";
  std::ifstream in(header);
  if (!in) throw InputError(job.source + ": its model " + job.model + " is built in; no header at " + header);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// `--cuda-arch N`: every CUDA kernel of a model compiled at run time, compiled for sm_N with
/// NVRTC (or from the cache), and what ptxas says each uses.
void print_cuda_kernels(std::ostream& out, const ModelSource& src, const ModelInfo& m, int arch) {
#if defined(ODEATLAS_HAVE_CUDA)
  const std::string type = model_type(src);
  const std::vector<std::string> expressions = all_kernel_expressions(type, m.variational);
  const CudaKernelObject k = cuda_kernels(src, runtime_model_key(src), arch, expressions);
  out << fmt::format("CUDA kernels of {} for sm_{} (NVRTC {}), {}:\n", model_display_name(m.name), arch, nvrtc_version(),
                     k.built ? fmt::format("compiled in {:.1f} s", k.seconds) : std::string("from the cache"));
  const std::vector<std::string> resources = kernel_resources(k);
  for (std::size_t i = 0; i < expressions.size(); ++i) {
    std::string name = expressions[i].substr(expressions[i].find('<'));
    for (const std::string& drop : {std::string("odeatlas::"), type + ", ", ", " + type})
      for (std::size_t at; (at = name.find(drop)) != std::string::npos;) name.erase(at, drop.size());
    // "&odeatlas::ring_kernel<...>" -> "ring"
    const std::size_t from = expressions[i].find("::") + 2, to = expressions[i].find("_kernel<");
    const std::string kind = expressions[i].substr(from, to - from);
    out << fmt::format("  {:<72} {}\n", kind + name, resources[i]);
  }
#else
  (void)out, (void)src, (void)m, (void)arch;
  throw InputError("models: --cuda-arch: this odeatlas was built without CUDA");
#endif
}

}  // namespace

void print_models(std::ostream& out, const ModelsArguments& a) {
  if (!a.model_file.empty() && !a.job.empty()) throw InputError("models: --model-file or --job, not both");
  if (a.source && a.model_file.empty() && a.job.empty()) throw InputError("models: --source needs --job or --model-file");
  if (!a.sets.empty() && a.job.empty()) throw InputError("models: --set needs --job");
  if (a.cuda_arch && a.model_file.empty() && a.job.empty()) throw InputError("models: --cuda-arch needs --job or --model-file");
  std::vector<ModelInfo> models = model_catalog();
  std::string from;
  if (!a.model_file.empty()) {
    const ModelSource src = read_model_file(a.model_file);
    if (a.source) {
      out << src.text;
      return;
    }
    models = {load_runtime_model(src)};
    from = ", from " + a.model_file + ", compiled at run time";
    if (a.cuda_arch) return print_cuda_kernels(out, src, models.front(), a.cuda_arch);
  }
  if (!a.job.empty()) {
    const Job job = load_job(a.job, a.sets);
    if (a.source) {
      out << model_source_of(job);
      return;
    }
    models = {find_model(job.model)};
    if (a.cuda_arch) {
      if (job.model_source.empty())
        throw InputError("models: --cuda-arch: " + job.model + " is built in; its kernels are compiled into odeatlas");
      return print_cuda_kernels(out, {job.model_source, models.front().origin}, models.front(), a.cuda_arch);
    }
    const std::string& origin = models.front().origin;
    const bool equations = origin.size() > 8 && origin.compare(origin.size() - 8, 8, " [model]") == 0;
    if (!job.model_source.empty()) from = (equations ? ", the [model] of " : ", the model file of ") + a.job + ", compiled at run time";
  }
  for (const ModelInfo& m : models) {
    const std::string name = model_display_name(m.name);
    out << fmt::format("{}  (dimension {}, state {}){}\n  {}\n", name, m.dimension, m.component_names(), from, m.description);
    out << "  parameters:\n";
    for (const ParameterSpec& p : m.parameters)
      out << fmt::format("    {:<10} default {:<12.10g} [{}]  {}\n", p.name, p.default_value, p.unit, p.description);
    if (!m.events.empty()) {
      out << "  events:\n";
      for (const EventSpec& e : m.events) {
        const char* dir = e.direction == Direction::rising ? "rising" : e.direction == Direction::falling ? "falling" : "both";
        out << fmt::format("    {:<10} {:<8} {}\n", e.name, dir, e.description);
      }
    }
    out << "\n";
  }
}

}  // namespace odeatlas

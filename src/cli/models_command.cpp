// `odeatlas models`: the registered models, their parameters and events.
#include "src/cli/models_command.hpp"

#include <fmt/format.h>

#include <fstream>
#include <sstream>

#include "src/job/job_parser.hpp"
#include "src/model_catalog.hpp"
#include "src/runtime/runtime_models.hpp"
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

}  // namespace

void print_models(std::ostream& out, const ModelsArguments& a) {
  if (!a.model_file.empty() && !a.job.empty()) throw InputError("models: --model-file or --job, not both");
  if (a.source && a.model_file.empty() && a.job.empty()) throw InputError("models: --source needs --job or --model-file");
  if (!a.sets.empty() && a.job.empty()) throw InputError("models: --set needs --job");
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
  }
  if (!a.job.empty()) {
    const Job job = load_job(a.job, a.sets);
    if (a.source) {
      out << model_source_of(job);
      return;
    }
    models = {find_model(job.model)};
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

// `odeatlas models`: the registered models, their parameters and events.
#include "src/cli/models_command.hpp"

#include <fmt/format.h>

#include "src/model_catalog.hpp"
#include "src/runtime/runtime_models.hpp"

namespace odeatlas {

void print_models(std::ostream& out, const std::string& model_file) {
  std::vector<ModelInfo> models = model_catalog();
  if (!model_file.empty()) models = {load_runtime_model(read_model_file(model_file))};
  for (const ModelInfo& m : models) {
    const std::string name = model_display_name(m.name);
    out << fmt::format("{}  (dimension {}, state y1..y{}){}\n  {}\n", name, m.dimension, m.dimension,
                       model_file.empty() ? "" : ", from " + model_file + ", compiled at run time", m.description);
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

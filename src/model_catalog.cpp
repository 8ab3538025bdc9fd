// Host-side descriptions of the built-in models, from their entries (src/backends/model_entry.hpp).
#include "src/model_catalog.hpp"

#include <fmt/format.h>

#include <cmath>

#include "src/backends/model_entry.hpp"
#include "src/util/errors.hpp"

namespace odeatlas {
namespace {

template <class Item>
std::string known_names(const std::vector<Item>& items) {
  std::string s;
  for (const Item& i : items) s += (s.empty() ? "" : ", ") + std::string(i.name);
  return s.empty() ? "none" : s;
}

}  // namespace

int ModelInfo::parameter_index(const std::string& parameter) const {
  for (std::size_t i = 0; i < parameters.size(); ++i)
    if (parameter == parameters[i].name) return int(i);
  throw InputError("model " + name + " has no parameter '" + parameter + "' (it has: " + known_names(parameters) + ")");
}

int ModelInfo::event_index(const std::string& event) const {
  for (std::size_t i = 0; i < events.size(); ++i)
    if (event == events[i].name) return int(i);
  throw InputError("model " + name + " has no event '" + event + "' (it has: " + known_names(events) + ")");
}

int ModelInfo::component_index(const std::string& component) const {
  for (int i = 0; i < dimension; ++i)
    if (component == "y" + std::to_string(i + 1) || component == state_name(i)) return i;
  throw InputError("'" + component + "' is not a state component of " + model_display_name(name) + ": it has " +
                   std::to_string(dimension) + " (" + component_names() + ")");
}

std::string ModelInfo::state_name(int i) const {
  return i >= 0 && static_cast<std::size_t>(i) < states.size() ? states[static_cast<std::size_t>(i)] : std::string();
}

std::string ModelInfo::component_names() const {
  std::string out = dimension == 1 ? "y1" : "y1..y" + std::to_string(dimension);
  if (!states.empty()) {
    out += ", or ";
    for (std::size_t i = 0; i < states.size(); ++i) out += (i ? ", " : "") + states[i];
  }
  return out;
}

void ModelInfo::check_parameter(int index, double value) const {
  const ParameterSpec& p = parameters.at(static_cast<std::size_t>(index));
  if (within_bounds(p, value)) return;
  auto bound = [](double v) { return std::isinf(v) ? std::string(v < 0 ? "-inf" : "inf") : fmt::format("{:g}", v); };
  throw InputError(fmt::format("{} = {:g} is outside the physical range {}{}, {}{} of {} ({})", p.name, value,
                               p.lower_exclusive ? "(" : "[", bound(p.lower), bound(p.upper), p.upper_exclusive ? ")" : "]",
                               name, p.description));
}

void ModelInfo::check_parameters(const std::vector<double>& values) const {
  for (std::size_t i = 0; i < values.size(); ++i) check_parameter(static_cast<int>(i), values[i]);
  if (invalid)
    if (const char* why = invalid(values.data())) throw InputError(name + ": " + why);
}

std::vector<double> ModelInfo::default_parameters() const {
  std::vector<double> v;
  for (const ParameterSpec& p : parameters) v.push_back(p.default_value);
  return v;
}

const std::vector<ModelInfo>& model_catalog() {
  static const std::vector<ModelInfo> catalog = [] {
    std::vector<ModelInfo> c;
    for (const ModelEntry& e : model_entries()) c.push_back(e.info);
    return c;
  }();
  return catalog;
}

std::string model_display_name(const std::string& name) { return name.substr(0, name.find('@')); }

const ModelInfo& find_model(const std::string& name) {
  for (const ModelInfo& m : model_catalog())
    if (m.name == name) return m;
  for (const ModelEntry& e : runtime_model_entries())  // models compiled at run time, by their key
    if (e.info.name == name) return e.info;
  throw InputError("unknown model '" + name + "' (known: " + known_names(model_catalog()) + ")");
}

}  // namespace odeatlas

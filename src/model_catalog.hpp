// Host-side descriptions of the registered models: names, parameters, events, for the CLI.
#pragma once

#include <string>
#include <vector>

#include "kernels/model_traits.hpp"

namespace odeatlas {

struct ModelInfo {
  std::string name;
  std::string description;
  int dimension = 0;
  std::vector<ParameterSpec> parameters;
  std::vector<EventSpec> events;

  /// Index of the named parameter; InputError listing the known ones otherwise.
  int parameter_index(const std::string& parameter) const;
  /// Index of the named event; InputError listing the known ones otherwise.
  int event_index(const std::string& event) const;
  std::vector<double> default_parameters() const;
  /// InputError naming the parameter when `value` is outside its physical range.
  void check_parameter(int index, double value) const;
};

const std::vector<ModelInfo>& model_catalog();

/// The named model; InputError listing the known ones otherwise.
const ModelInfo& find_model(const std::string& name);

}  // namespace odeatlas

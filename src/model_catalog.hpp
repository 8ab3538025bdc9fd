// Host-side descriptions of the built-in models: names, parameters, events, for the CLI
// (src/model_description.hpp makes them from a model type; the backends' model entries hold them).
#pragma once

#include <string>
#include <vector>

#include "kernels/model_traits.hpp"

namespace odeatlas {

struct ModelInfo {
  std::string name;
  std::string description;
  int dimension = 0;
  /// The components' own names, when the model gives them (`states`); y1..yN name them always.
  std::vector<std::string> states;
  std::vector<ParameterSpec> parameters;
  std::vector<EventSpec> events;
  /// The model's own check of parameter relations (nullptr: none); a message when invalid.
  const char* (*invalid)(const double*) = nullptr;
  /// The second forcing period in units of the first, for a global section (nullptr: none).
  double (*second_period)(const double*) = nullptr;
  /// Where a model compiled at run time came from (its model file); empty for a built-in one.
  std::string origin;
  /// Whether it has a variational equation (Lyapunov exponents); why not, when it has none.
  bool variational = false;
  std::string no_variational_reason;

  /// Index of the named parameter; InputError listing the known ones otherwise.
  int parameter_index(const std::string& parameter) const;
  /// Index of the named event; InputError listing the known ones otherwise.
  int event_index(const std::string& event) const;
  /// Index of the named state component (y1..yN, or the model's name for it); InputError otherwise.
  int component_index(const std::string& component) const;
  /// The model's name for component i; empty when it gives none.
  std::string state_name(int i) const;
  /// "y1..y3" or "y1..y2, or x, v", for messages.
  std::string component_names() const;
  std::vector<double> default_parameters() const;
  /// InputError naming the parameter when `value` is outside its physical range.
  void check_parameter(int index, double value) const;
  /// Every range, and the model's relations between parameters.
  void check_parameters(const std::vector<double>& values) const;
};

/// The built-in models (a run-time model is not among them: src/runtime/runtime_models.hpp).
const std::vector<ModelInfo>& model_catalog();

/// The name a model gave itself: a built-in's name, or a run-time model's key ("NAME@HASH",
/// src/runtime/runtime_models.hpp) without its hash.
std::string model_display_name(const std::string& name);

/// The named model, built-in or run-time (by its key); InputError listing the built-in ones otherwise.
const ModelInfo& find_model(const std::string& name);

}  // namespace odeatlas

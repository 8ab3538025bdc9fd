// `odeatlas models`: the registered models, their parameters and events.
#pragma once

#include <ostream>
#include <string>

namespace odeatlas {

/// Every built-in model; with `model_file`, that file's model alone (compiled at run time).
void print_models(std::ostream& out, const std::string& model_file = "");

}  // namespace odeatlas

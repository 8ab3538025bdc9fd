// `odeatlas models`: the registered models, their parameters and events.
#pragma once

#include <ostream>

namespace odeatlas {

void print_models(std::ostream& out);

}  // namespace odeatlas

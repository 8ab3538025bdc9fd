// Looking up models and methods by name (see model_entry.hpp).
#include "src/backends/model_entry.hpp"

#include <stdexcept>

#include "kernels/methods/all_methods.hpp"

namespace odeatlas {

static_assert(AllMethods::size == method_count, "the entry tables hold one column per method");

int method_index(const std::string& method) {
  int index = -1, k = 0;
  AllMethods::for_each([&](auto tag) {
    if (method == decltype(tag)::type::name) index = k;
    ++k;
  });
  return index;
}

const ModelEntry& model_entry(const std::string& name) {
  for (const ModelEntry& e : model_entries())
    if (e.info.name == name) return e;
  throw std::invalid_argument("unknown model '" + name + "'");
}

}  // namespace odeatlas

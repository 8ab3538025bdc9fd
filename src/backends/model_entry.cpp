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

namespace {
std::deque<ModelEntry>& runtime_entries() {
  static std::deque<ModelEntry> entries;  // a deque: registering keeps the others where they are
  return entries;
}
}  // namespace

const std::deque<ModelEntry>& runtime_model_entries() { return runtime_entries(); }

const ModelEntry& register_model_entry(ModelEntry entry) {
  runtime_entries().push_back(std::move(entry));
  return runtime_entries().back();
}

const ModelEntry& model_entry(const std::string& name) {
  for (const ModelEntry& e : model_entries())
    if (e.info.name == name) return e;
  for (const ModelEntry& e : runtime_entries())
    if (e.info.name == name) return e;
  throw std::invalid_argument("unknown model '" + name + "'");
}

}  // namespace odeatlas

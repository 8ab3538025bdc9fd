// Compile-time lists of types and a runtime visit by name: how strings from a job or the
// command line select a model or method template instance.
#pragma once

#include <cstring>
#include <utility>

namespace odeatlas {

template <class T>
struct Tag {
  using type = T;
};

template <class... T>
struct TypeList {
  static constexpr int size = static_cast<int>(sizeof...(T));
  /// Calls f(Tag<T>{}) for every type, in order.
  template <class F>
  static void for_each(F&& f) {
    (f(Tag<T>{}), ...);
  }
  /// Calls f(Tag<T>{}) for the type whose T::name equals `name`; false if there is none.
  template <class F>
  static bool visit(const char* name, F&& f) {
    bool found = false;
    ((!found && std::strcmp(T::name, name) == 0 ? (f(Tag<T>{}), found = true) : false), ...);
    return found;
  }
};

}  // namespace odeatlas

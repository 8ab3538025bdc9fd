// Filling a model's entry tables (model_entry.hpp) for one backend: the same keys on every
// backend, each backend giving the function of a key.
#pragma once

#include "kernels/methods/all_methods.hpp"
#include "kernels/model_traits.hpp"
#include "kernels/tangent.hpp"
#include "kernels/type_list.hpp"
#include "src/backends/model_entry.hpp"

namespace odeatlas {

/// For every method: batch[m][0] = batch_of(Tag<Method>{}, Tag<Model>{}), and batch[m][1] the
/// same with Tangent<Model> where the model has a variational equation (else it stays null).
template <class Model, class Batch, class BatchOf>
void fill_batch_entries(Batch (&batch)[method_count][2], BatchOf batch_of) {
  int m = 0;
  AllMethods::for_each([&](auto method) {
    batch[m][0] = batch_of(method, Tag<Model>{});
    if constexpr (has_variational_equation_v<Model>) batch[m][1] = batch_of(method, Tag<Tangent<Model>>{});
    ++m;
  });
}

/// fill_batch_entries's batches, and trace[m] = trace_of(Tag<Method>{}, Tag<Model>{}).
template <class Model, class Batch, class Trace, class BatchOf, class TraceOf>
void fill_entries(Batch (&batch)[method_count][2], Trace (&trace)[method_count], BatchOf batch_of, TraceOf trace_of) {
  fill_batch_entries<Model>(batch, batch_of);
  int m = 0;
  AllMethods::for_each([&](auto method) { trace[m++] = trace_of(method, Tag<Model>{}); });
}

}  // namespace odeatlas

// What a batch kernel can write per problem: one table entry per output (its element type, its
// rows per problem, when it exists at all, what else it needs), and the sets of them a request
// asks for. The atlas's fields (src/fields/field_table.hpp) are made from these outputs.
#pragma once

#include <cstdint>
#include <initializer_list>

#include "kernels/hd.hpp"

namespace odeatlas {

/// Every per-problem output of the batch kernel, in the order of output_table.
enum class Output : int {
  final_time, final_state, status, accepted, rejected, rhs_evaluations, event_counts,
  sections, section_counts, period, collapse, lyapunov, maxima, minima,
  event_time, event_state, min_speed, winding, transient_length, time_of_max,
};

/// Element types of outputs and of atlas fields (i8 only in the atlas: the status codes).
enum class Element { i8, i32, i64, f64 };

template <Element E>
struct element_type;
template <> struct element_type<Element::i8> { using type = signed char; };
template <> struct element_type<Element::i32> { using type = int; };
template <> struct element_type<Element::i64> { using type = long long; };
template <> struct element_type<Element::f64> { using type = double; };

/// Rows an output has per problem (a dimension-N model with NE events, a section ring of
/// `capacity` slots): `state` counts a variational run's tangent vector and its log-norm,
/// `system` the system's own components alone.
enum class Rows { one, state, system, events, pair, section_ring };

/// When an output exists: always, only for a model with events, only for a section protocol.
enum class Exists { always, with_events, with_sections };

struct OutputSpec {
  Output output;
  const char* name;
  Element element;
  Rows rows;
  Exists exists;
  int needs;         ///< another output this one is computed from (-1: none)
  bool variational;  ///< the model runs with its variational equation (Tangent<Model>)
};

constexpr OutputSpec output_table[] = {
    {Output::final_time, "final_time", Element::f64, Rows::one, Exists::always, -1, false},
    {Output::final_state, "final_state", Element::f64, Rows::state, Exists::always, -1, false},
    {Output::status, "status", Element::i32, Rows::one, Exists::always, -1, false},
    {Output::accepted, "accepted", Element::i64, Rows::one, Exists::always, -1, false},
    {Output::rejected, "rejected", Element::i64, Rows::one, Exists::always, -1, false},
    {Output::rhs_evaluations, "rhs_evaluations", Element::i64, Rows::one, Exists::always, -1, false},
    {Output::event_counts, "event_counts", Element::i64, Rows::events, Exists::with_events, -1, false},
    {Output::sections, "sections", Element::f64, Rows::section_ring, Exists::with_sections, int(Output::section_counts), false},
    {Output::section_counts, "section_counts", Element::i32, Rows::one, Exists::with_sections, -1, false},
    {Output::period, "period", Element::i32, Rows::one, Exists::with_sections, int(Output::sections), false},
    {Output::collapse, "collapse", Element::f64, Rows::pair, Exists::always, -1, false},
    {Output::lyapunov, "lyapunov", Element::f64, Rows::one, Exists::always, -1, true},
    {Output::maxima, "maxima", Element::f64, Rows::system, Exists::always, -1, false},
    {Output::minima, "minima", Element::f64, Rows::system, Exists::always, -1, false},
    {Output::event_time, "event_time", Element::f64, Rows::one, Exists::with_events, -1, false},
    {Output::event_state, "event_state", Element::f64, Rows::state, Exists::with_events, -1, false},
    {Output::min_speed, "min_speed", Element::f64, Rows::one, Exists::always, -1, false},
    {Output::winding, "winding", Element::f64, Rows::one, Exists::always, -1, false},
    {Output::transient_length, "transient_length", Element::i32, Rows::one, Exists::always, -1, false},
    {Output::time_of_max, "time_of_max", Element::f64, Rows::system, Exists::always, -1, false},
};

constexpr int output_count = static_cast<int>(sizeof(output_table) / sizeof(output_table[0]));

constexpr const OutputSpec& output_spec(Output o) { return output_table[static_cast<int>(o)]; }

/// The table is in enum order (output_spec indexes it).
constexpr bool output_table_in_order() {
  for (int k = 0; k < output_count; ++k)
    if (static_cast<int>(output_table[k].output) != k) return false;
  return true;
}
static_assert(output_table_in_order(), "output_table must list the outputs in the order of enum Output");
static_assert(output_count <= 32, "OutputSet holds 32 outputs");

/// The element type of output O.
template <Output O>
using output_element_t = typename element_type<output_spec(O).element>::type;

/// A set of outputs; adding one adds what it is computed from.
class OutputSet {
 public:
  constexpr OutputSet() = default;
  constexpr OutputSet(std::initializer_list<Output> outputs) {
    for (Output o : outputs) add(o);
  }
  constexpr OutputSet& add(Output o) {
    for (int k = static_cast<int>(o); k >= 0; k = output_table[k].needs) bits_ |= 1u << k;
    return *this;
  }
  constexpr OutputSet& add(OutputSet s) {
    bits_ |= s.bits_;
    return *this;
  }
  constexpr OutputSet& remove(Output o) {
    bits_ &= ~(1u << static_cast<int>(o));
    return *this;
  }
  constexpr bool has(Output o) const { return (bits_ >> static_cast<int>(o)) & 1u; }
  /// Whether any output of the set needs the variational equation.
  constexpr bool variational() const {
    for (int k = 0; k < output_count; ++k)
      if (has(static_cast<Output>(k)) && output_table[k].variational) return true;
    return false;
  }
  constexpr bool operator==(const OutputSet& o) const { return bits_ == o.bits_; }

 private:
  std::uint32_t bits_ = 0;
};

/// Recorded in every batch whatever was asked: how each problem ended and what it cost.
constexpr OutputSet always_recorded{Output::status, Output::accepted, Output::rhs_evaluations};

/// Where a batch kernel writes its outputs: one pointer per output, null when not recorded.
struct OutputPointers {
  void* pointers[output_count] = {};
  template <Output O>
  ODEATLAS_HD output_element_t<O>* get() const {
    return static_cast<output_element_t<O>*>(pointers[static_cast<int>(O)]);
  }
};

}  // namespace odeatlas

// A field's values for one tile (see field_values.hpp).
#include "src/atlas/field_values.hpp"

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <type_traits>

#include "src/atlas/field_layout.hpp"
#include "src/util/huge_pages.hpp"

namespace odeatlas {
namespace {

/// From the batch's [row][problem] layout to [problem][selected rows].
template <class T>
void interleave(const std::vector<T>& soa, long long n, const std::vector<int>& rows, std::vector<T>& out) {
  assign_in_huge_pages(out, static_cast<std::size_t>(n) * rows.size());
  for (long long i = 0; i < n; ++i)
    for (std::size_t r = 0; r < rows.size(); ++r)
      out[static_cast<std::size_t>(i) * rows.size() + r] = soa[static_cast<std::size_t>(rows[r] * n + i)];
}

/// The section ring [slot][component][problem] -> [problem][the last K, oldest first][component].
void last_section_points(const BatchResult& b, long long n, const Job& job, std::vector<double>& out) {
  const std::size_t K = static_cast<std::size_t>(kept_section_points(job)), nc = job.components.size();
  const std::size_t dim = static_cast<std::size_t>(b.dimension), un = static_cast<std::size_t>(n);
  const std::vector<double>& ring = b.get<Output::sections>();
  const std::vector<int>& counts = b.get<Output::section_counts>();
  assign_in_huge_pages(out, un * K * nc, double(NAN));
  for (std::size_t i = 0; i < un; ++i) {
    const std::size_t count = static_cast<std::size_t>(counts[i]);
    const std::size_t kept = std::min(count, K);
    for (std::size_t k = 0; k < kept; ++k) {
      const std::size_t slot = (count - kept + k) % K, row = K - kept + k;
      for (std::size_t c = 0; c < nc; ++c)
        out[(i * K + row) * nc + c] = ring[(slot * dim + static_cast<std::size_t>(job.components[c])) * un + i];
    }
  }
}

template <class T>
std::vector<T>& storage(FieldValues& v) {
  if constexpr (std::is_same_v<T, signed char>) return v.i8;
  else if constexpr (std::is_same_v<T, int>) return v.i32;
  else if constexpr (std::is_same_v<T, long long>) return v.i64;
  else return v.f64;
}

/// Calls f(T{}) with T the C++ type of element e.
template <class F>
void with_element(Element e, F&& f) {
  switch (e) {
    case Element::i8: return f(static_cast<signed char>(0));
    case Element::i32: return f(0);
    case Element::i64: return f(0LL);
    case Element::f64: return f(0.0);
  }
}

/// Batch output values U as field values T: rows `rows` of it interleaved, or the output as it
/// is (pointed at where the types agree, converted where they do not: the status codes).
template <class T, class U>
void from_rows(const std::vector<U>& soa, long long n, const std::vector<int>* rows, FieldValues& out) {
  std::vector<T>& own = storage<T>(out);
  if constexpr (std::is_same_v<T, U>) {
    if (!rows) {
      out.data = soa.data();
      return;
    }
    interleave(soa, n, *rows, own);
  } else {
    std::vector<U> picked;
    if (rows) interleave(soa, n, *rows, picked);
    const std::vector<U>& from = rows ? picked : soa;
    own.assign(from.begin(), from.end());
  }
  out.data = own.data();
}

/// A batch output as field values of type T (see from_rows).
template <class T>
void from_output(const BatchResult& b, Output o, long long n, const std::vector<int>* rows, FieldValues& out) {
  if (b.size(o) < static_cast<std::size_t>(n) * (rows ? rows->size() : 1))
    throw std::logic_error(std::string("batch output ") + output_spec(o).name + " was not recorded");
  switch (output_spec(o).element) {
    case Element::i32: return from_rows<T>(b.buffer<int>(o), n, rows, out);
    case Element::i64: return from_rows<T>(b.buffer<long long>(o), n, rows, out);
    case Element::f64: return from_rows<T>(b.buffer<double>(o), n, rows, out);
    case Element::i8: break;
  }
  throw std::logic_error("batch outputs have no int8 elements");
}

}  // namespace

bool needs_attractors(const Job& job) {
  for (Field f : job.fields) {
    const Source s = field_spec(f).source;
    if (s == Source::attractor || s == Source::attractor_count || s == Source::basin_share) return true;
  }
  return false;
}

void field_values(const FieldSpec& spec, const TileResult& tile, const Job& job, const Attractors& attractors,
                  FieldValues& out) {
  const BatchResult& b = tile.batch;
  const long long n = static_cast<long long>(b.get<Output::status>().size());
  out.data = nullptr;
  with_element(spec.element, [&](auto tag) {
    using T = decltype(tag);
    switch (spec.source) {
      case Source::output: from_output<T>(b, spec.output, n, nullptr, out); break;
      case Source::output_components: from_output<T>(b, spec.output, n, &job.components, out); break;
      case Source::output_rows: {
        const std::size_t total = b.size(spec.output);
        std::vector<int> rows(n > 0 ? total / static_cast<std::size_t>(n) : 0);
        std::iota(rows.begin(), rows.end(), 0);
        from_output<T>(b, spec.output, n, &rows, out);
        break;
      }
      case Source::initial_state:
        if constexpr (std::is_same_v<T, double>) {
          interleave(tile.y0, n, job.components, out.f64);
          out.data = out.f64.data();
        }
        break;
      case Source::section_points:
        if constexpr (std::is_same_v<T, double>) {
          last_section_points(b, n, job, out.f64);
          out.data = out.f64.data();
        }
        break;
      case Source::attractor: out.data = attractors.index.data(); break;
      case Source::attractor_count: out.data = attractors.count.data(); break;
      case Source::basin_share: out.data = attractors.share.data(); break;
    }
  });
  if (!out.data) throw std::logic_error(std::string("field ") + spec.name + ": no values of its type from its source");
}

}  // namespace odeatlas

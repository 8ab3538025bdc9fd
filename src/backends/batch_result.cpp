// The sizes of a batch's outputs (see BatchResult in backend.hpp).
#include "src/backends/backend.hpp"

namespace odeatlas {

std::size_t BatchResult::size(Output o) const {
  switch (output_spec(o).element) {
    case Element::i32: return buffer<int>(o).size();
    case Element::i64: return buffer<long long>(o).size();
    case Element::f64: return buffer<double>(o).size();
    case Element::i8: break;
  }
  return 0;
}

}  // namespace odeatlas

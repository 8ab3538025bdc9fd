// The sizes of a batch's outputs (see BatchResult in backend.hpp), and a stream of batches
// computed one at a time.
#include "src/backends/backend.hpp"

#include "src/util/clock.hpp"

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

void Backend::run_stream(BatchStream& stream) {
  BatchRequest rq;
  long long tag = 0;
  while (stream.next(rq, tag)) {
    BatchResult r;
    const auto t0 = std::chrono::steady_clock::now();
    run(rq, r);
    stream.done(tag, std::move(rq), std::move(r), seconds_since(t0));
    rq = BatchRequest{};
  }
}

}  // namespace odeatlas

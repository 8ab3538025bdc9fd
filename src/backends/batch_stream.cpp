// A stream of batches computed one at a time: what every backend does unless it overlaps them
// (see BatchStream in backend.hpp).
#include "src/backends/backend.hpp"
#include "src/util/clock.hpp"

namespace odeatlas {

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

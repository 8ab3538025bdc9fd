// Many tiles in one kernel (the CUDA backend's run_stream with kernel tiles,
// src/backends/cuda_tile_stream.hpp) against one kernel a batch: every tile comes back once,
// with the same numbers bit for bit. Skips cleanly without a usable GPU.
#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <string>

#include "src/backends/backend.hpp"

namespace odeatlas {
namespace {

/// The problems of one request handed out as batches of `size` (the last one smaller), their
/// results kept by tag.
class Slices final : public BatchStream {
 public:
  Slices(const BatchRequest& whole, long long size) : whole_(whole), size_(size) {}
  long long largest_batch() const override { return size_; }
  long long batch_count() const override { return (whole_.count + size_ - 1) / size_; }
  bool next(BatchRequest& rq, long long& tag) override {
    const long long a = handed_ * size_, n = whole_.count;
    if (a >= n) return false;
    const long long count = std::min(size_, n - a);
    rq = whole_;
    rq.count = count;
    rq.y0 = rows(whole_.y0, a, count);
    rq.params = rows(whole_.params, a, count);
    rq.section_periods = rows(whole_.section_periods, a, count);
    tag = handed_++;
    return true;
  }
  void done(long long tag, BatchRequest&&, BatchResult&& r, double) override {
    EXPECT_EQ(results.count(tag), 0u) << "tile " << tag << " came back twice";
    results[tag] = std::move(r);
    order.push_back(tag);
  }
  std::map<long long, BatchResult> results;
  std::vector<long long> order;

 private:
  std::vector<double> rows(const std::vector<double>& all, long long a, long long count) const {
    std::vector<double> out;
    if (all.empty()) return out;
    const long long n = whole_.count, k = static_cast<long long>(all.size()) / n;
    for (long long r = 0; r < k; ++r) out.insert(out.end(), all.begin() + r * n + a, all.begin() + r * n + a + count);
    return out;
  }
  const BatchRequest& whole_;
  long long size_, handed_ = 0;
};

/// Every output of each tile equals the whole batch's problems at its place.
template <class T>
void expect_tile_rows(const std::vector<T>& whole, long long n, const std::vector<T>& tile, long long a, long long count,
                      const char* what, long long tag) {
  if (whole.empty()) {
    EXPECT_TRUE(tile.empty()) << what;
    return;
  }
  const long long k = static_cast<long long>(whole.size()) / n;
  ASSERT_EQ(static_cast<long long>(tile.size()), k * count) << what << ", tile " << tag;
  long long differ = 0;
  for (long long r = 0; r < k; ++r)
    for (long long j = 0; j < count; ++j) {
      const T x = whole[static_cast<std::size_t>(r * n + a + j)], y = tile[static_cast<std::size_t>(r * count + j)];
      differ += !(x == y || (x != x && y != y));
    }
  EXPECT_EQ(differ, 0) << what << ", tile " << tag;
}

/// n damped driven Duffing oscillators x'' + 0.2 x' + x + x^3 = a cos t from rest with early
/// stop: transients of very different lengths, so tiles finish out of order.
BatchRequest duffing_tiles(long long n, bool lyapunov) {
  BatchRequest rq;
  rq.model = "duffing";
  rq.solver.method = "rkck45";
  rq.solver.rtol = {1e-9};
  rq.solver.atol = {1e-9};
  rq.count = n;
  const double pi = 3.14159265358979323846;
  rq.protocol.section_period = 2 * pi;
  rq.protocol.transient_periods = 150;
  rq.protocol.recorded_periods = 16;
  rq.protocol.t_end = rq.protocol.section_time(166);
  rq.protocol.early_stop.window = 24;
  rq.protocol.early_stop.max_period = 6;
  rq.protocol.early_stop.tolerance = 1e-7;
  rq.protocol.early_stop.recorded = 16;
  rq.outputs.add(Output::period).add(Output::transient_length).add(Output::sections);
  if (lyapunov) rq.outputs.add(Output::lyapunov);
  rq.section_points = 8;
  rq.period_tolerance = 1e-5;
  for (const double v : {0.2, 1.0}) rq.params.insert(rq.params.end(), n, v);  // k, b
  for (long long i = 0; i < n; ++i) rq.params.push_back(0.1 + 20.0 * double((i * 7919) % 3000) / 3000);  // a
  rq.params.insert(rq.params.end(), n, 1.0);  // omega
  rq.y0.assign(2 * n, 0.0);
  return rq;
}

/// n problems in tiles of `size` through `slots` slots against one kernel over all of them.
void check_ring(bool lyapunov, long long n, long long size, int slots) {
  std::string why;
  if (!cuda_usable(&why)) GTEST_SKIP() << why;
  setenv("ODEATLAS_CUDA_VARIANT", "occupancy", 1);  // the same register budget both ways
  const BatchRequest whole = duffing_tiles(n, lyapunov);
  BatchResult one;
  make_cuda_backend(0)->run(whole, one);
  Slices tiles(whole, size);
  make_cuda_backend(0, slots)->run_stream(tiles);
  unsetenv("ODEATLAS_CUDA_VARIANT");
  ASSERT_EQ(static_cast<long long>(tiles.results.size()), (n + size - 1) / size);
  for (const auto& [tag, r] : tiles.results) {
    const long long a = tag * size, count = std::min(size, n - a);
    for (const OutputSpec& o : output_table) {
      switch (o.element) {
        case Element::i32: expect_tile_rows(one.buffer<int>(o.output), n, r.buffer<int>(o.output), a, count, o.name, tag); break;
        case Element::i64:
          expect_tile_rows(one.buffer<long long>(o.output), n, r.buffer<long long>(o.output), a, count, o.name, tag);
          break;
        case Element::f64: expect_tile_rows(one.buffer<double>(o.output), n, r.buffer<double>(o.output), a, count, o.name, tag); break;
        case Element::i8: break;
      }
    }
  }
  std::string order;
  for (std::size_t k = 0; k < tiles.order.size() && k < 40; ++k) order += std::to_string(tiles.order[k]) + " ";
  std::printf("tiles came back in the order %s%s\n", order.c_str(), tiles.order.size() > 40 ? "..." : "");
}

TEST(CudaTileRing, TilesOfOneKernelEqualOneKernelATile) { check_ring(false, 90000, 7000, 4); }  // 13 tiles, 4 slots

TEST(CudaTileRing, VariationalTilesOfOneKernelEqualOneKernelATile) { check_ring(true, 90000, 7000, 4); }

// Far more threads than the ring's problems: most threads draw indices of tiles not yet
// published and wait, while the slots' short tiles are replaced many times over; a table of
// the newest tiles lost such indices (the kernel ended with tiles never complete).
TEST(CudaTileRing, ManyShortTilesThroughFewSlots) { check_ring(false, 60000, 40, 4); }  // 1,500 tiles, 4 slots

}  // namespace
}  // namespace odeatlas

// The CUDA backend's run_stream for one model: up to ctx.kernel_tiles tiles in one kernel's
// queue (cuda_tile_ring.hpp). One kernel runs for the whole stream; this host loop publishes
// each tile into a free slot of the ring (its inputs copied through pinned memory on a stream of
// its own while the kernel runs), waits for tiles' completion flags, copies each complete
// tile's outputs back, publishes the next tile in its slot and hands the finished one on. Host code only, like
// cuda_launch.hpp (g++ compiles it for models compiled at run time).
#pragma once

#include <cuda_runtime.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <list>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>

#include "src/backends/cuda_launch.hpp"
#include "src/backends/cuda_tile_ring.hpp"
#include "src/util/clock.hpp"

namespace odeatlas {

/// Page-locked host memory: the staging of a tile's copies (true DMA, no driver staging).
class PinnedBytes {
 public:
  explicit PinnedBytes(std::size_t bytes, unsigned flags = cudaHostAllocDefault) : bytes_(bytes) {
    check_cuda(cudaHostAlloc(&p_, std::max<std::size_t>(bytes, 16), flags), "cudaHostAlloc (the tile ring's staging)");
  }
  PinnedBytes(const PinnedBytes&) = delete;
  PinnedBytes& operator=(const PinnedBytes&) = delete;
  ~PinnedBytes() { cudaFreeHost(p_); }
  char* get() const { return static_cast<char*>(p_); }
  std::size_t size() const { return bytes_; }

 private:
  void* p_ = nullptr;
  std::size_t bytes_;
};

/// What the host tells the kernel and hears back: the word and the slots' ranges, kept here and
/// copied to their device mirrors in stream order; each slot's completion flag in mapped host
/// memory. Destroyed only once the kernel ended (the destructor cancels and waits for it).
class RingControl {
 public:
  RingControl(int slots, cudaStream_t kernel_stream, cudaStream_t copies)
      : slots_(slots), kernel_stream_(kernel_stream), copies_(copies),
        host_(sizeof(Word) * (1 + static_cast<std::size_t>(slots))),
        flags_(sizeof(int) * static_cast<std::size_t>(slots), cudaHostAllocMapped),
        device_word_(1, copies), device_ranges_(static_cast<std::size_t>(slots), copies) {
    std::memset(host_.get(), 0, host_.size());
    std::memset(flags_.get(), 0, flags_.size());
    check_cuda(cudaHostGetDevicePointer(&device_flags_, flags_.get(), 0), "cudaHostGetDevicePointer");
    check_cuda(cudaMemsetAsync(device_word_.get(), 0, sizeof(Word), copies_), "cudaMemsetAsync");
    check_cuda(cudaMemsetAsync(device_ranges_.get(), 0, sizeof(Word) * static_cast<std::size_t>(slots), copies_), "cudaMemsetAsync");
    check_cuda(cudaStreamSynchronize(copies_), "tile ring set-up");
  }
  RingControl(const RingControl&) = delete;
  RingControl& operator=(const RingControl&) = delete;
  ~RingControl() {
    word() |= ring_closed | ring_cancelled;
    cudaMemcpyAsync(device_word_.get(), &word(), sizeof(Word), cudaMemcpyHostToDevice, copies_);
    cudaStreamSynchronize(copies_);
    cudaStreamSynchronize(kernel_stream_);
  }

  /// The device's view of it.
  void point(TileRing& r) const {
    r.state = device_word_.get();
    r.ranges = device_ranges_.get();
    r.complete = static_cast<int*>(device_flags_);
    r.slots = slots_;
  }
  /// Publishes tile q into `slot` (free: its last tile complete): its range of sequence indices,
  /// then the word (copied in this order, after its inputs on `copies`; synchronises it).
  void publish(long long q, long long slot, long long start, long long count) {
    ranges()[slot] = ring_range(start, count);
    check_cuda(cudaMemcpyAsync(device_ranges_.get() + slot, ranges() + slot, sizeof(Word), cudaMemcpyHostToDevice, copies_),
               "tile ring range");
    word() = static_cast<Word>(q + 1) << 2 | (word() & 3);
    send_word();
  }
  void close() {
    word() |= ring_closed;
    send_word();
  }
  void cancel() {
    word() |= ring_closed | ring_cancelled;
    send_word();
  }
  /// Whether the tile in `slot` is complete; clears its flag when it is.
  bool take_complete(long long slot) {
    int* flag = reinterpret_cast<int*>(flags_.get()) + slot;
    if (!__atomic_load_n(flag, __ATOMIC_ACQUIRE)) return false;
    __atomic_store_n(flag, 0, __ATOMIC_RELAXED);
    return true;
  }

 private:
  using Word = unsigned long long;
  Word& word() const { return *reinterpret_cast<Word*>(host_.get()); }
  Word* ranges() const { return reinterpret_cast<Word*>(host_.get()) + 1; }
  void send_word() {
    check_cuda(cudaMemcpyAsync(device_word_.get(), &word(), sizeof(Word), cudaMemcpyHostToDevice, copies_), "tile ring word");
    check_cuda(cudaStreamSynchronize(copies_), "tile ring word");
  }
  int slots_;
  cudaStream_t kernel_stream_, copies_;
  PinnedBytes host_, flags_;
  void* device_flags_ = nullptr;
  DeviceArray<Word> device_word_;
  DeviceArray<Word> device_ranges_;
};

/// The byte layout of `rows` rows of `count` elements of `bytes` each, in a tile's own layout
/// (row pitch count) and in the ring's (row pitch ring_count, from problem `offset`).
struct TileRows {
  long long ring_count, offset, count, rows;
  std::size_t bytes;
  std::size_t ring_pitch() const { return static_cast<std::size_t>(ring_count) * bytes; }
  std::size_t tile_pitch() const { return static_cast<std::size_t>(count) * bytes; }
  std::size_t all() const { return tile_pitch() * static_cast<std::size_t>(rows); }
  char* in_ring(void* ring) const { return static_cast<char*>(ring) + static_cast<std::size_t>(offset) * bytes; }
  const char* in_ring(const void* ring) const { return static_cast<const char*>(ring) + static_cast<std::size_t>(offset) * bytes; }
};

/// Copies a tile's rows from `tile` into the ring through the pinned `staging` (at least
/// l.all() bytes) on `stream`; complete once the stream is synchronised.
inline void upload_rows(void* ring, const TileRows& l, const void* tile, char* staging, cudaStream_t stream) {
  if (l.rows <= 0 || l.count <= 0) return;
  std::memcpy(staging, tile, l.all());
  check_cuda(cudaMemcpy2DAsync(l.in_ring(ring), l.ring_pitch(), staging, l.tile_pitch(), l.tile_pitch(),
                               static_cast<std::size_t>(l.rows), cudaMemcpyHostToDevice, stream),
             "tile upload");
}

/// Copies a tile's rows from the ring into `tile` through the pinned `staging`; complete on return.
inline void download_rows(const void* ring, const TileRows& l, void* tile, char* staging, cudaStream_t stream) {
  if (l.rows <= 0 || l.count <= 0) return;
  check_cuda(cudaMemcpy2DAsync(staging, l.tile_pitch(), l.in_ring(ring), l.ring_pitch(), l.tile_pitch(),
                               static_cast<std::size_t>(l.rows), cudaMemcpyDeviceToHost, stream),
             "tile download");
  check_cuda(cudaStreamSynchronize(stream), "tile download");
  std::memcpy(tile, staging, l.all());
}

/// A request of `count` problems with `rq`'s outputs and settings but none of its problems: what
/// layout_batch sizes the storage from.
inline BatchRequest layout_request(const BatchRequest& rq, long long count) {
  BatchRequest shape;
  shape.protocol = rq.protocol;
  shape.outputs = rq.outputs;
  shape.section_points = rq.section_points;
  shape.max_period = rq.max_period;
  shape.period_tolerance = rq.period_tolerance;
  shape.winding_hysteresis = rq.winding_hysteresis;
  shape.count = count;
  return shape;
}

/// Bytes of device memory one problem of `rq`'s kind takes in the ring: outputs, work space
/// and inputs.
template <class Model>
std::size_t ring_bytes_per_problem(const BatchRequest& rq) {
  const BatchRequest one = layout_request(rq, 1);
  BatchResult ignored;
  std::size_t bytes = 0;
  layout_batch<Model>(
      one, ignored,
      [&](auto& vec, long long n) {
        bytes += static_cast<std::size_t>(n) * sizeof(typename std::decay_t<decltype(vec)>::value_type);
        return static_cast<typename std::decay_t<decltype(vec)>::value_type*>(nullptr);
      },
      [&](long long n) {
        bytes += static_cast<std::size_t>(n) * sizeof(double);
        return static_cast<double*>(nullptr);
      });
  return bytes + sizeof(double) * (Model::dimension + coefficient_count_v<Model> + 1);
}

template <class Method, class Model, class Kernels>
void cuda_stream_with(const Kernels& kernels, BatchRequest& first, long long first_tag, BatchStream& stream, CudaContext& ctx) {
  check_cuda(cudaSetDevice(ctx.device), "cudaSetDevice");
  constexpr int NC = coefficient_count_v<Model>;
  const long long capacity = std::max(stream.largest_batch(), first.count);
  // The ring's slots: as many as asked for, within 3/4 of the GPU's free memory.
  std::size_t free_bytes = 0, total_bytes = 0;
  check_cuda(cudaMemGetInfo(&free_bytes, &total_bytes), "cudaMemGetInfo");
  const std::size_t per_problem = ring_bytes_per_problem<Model>(first);
  const double per_tile = static_cast<double>(per_problem) * static_cast<double>(capacity);
  const int wanted = static_cast<int>(std::min<long long>(ctx.kernel_tiles, std::max(1LL, stream.batch_count())));
  const int slots = std::max(1, std::min(wanted, static_cast<int>(0.75 * static_cast<double>(free_bytes) / per_tile)));
  if (slots < wanted)
    spdlog::warn("--kernel-tiles {}: {} tiles of {} problems fit this GPU's free memory; holding {}", ctx.kernel_tiles, slots, capacity, slots);
  const long long ring_count = capacity * slots;

  // The ring's storage: one BatchView over slots x capacity problems.
  const BatchRequest shape = layout_request(first, ring_count);
  BatchResult ring_outputs;  // host mirrors never filled: tiles are copied back one by one
  DeviceOutputs out{ctx.stream};
  BatchView v = layout_batch<Model>(
      shape, ring_outputs, [&](auto& vec, long long n) { return out.alloc(vec, n); }, [&](long long n) { return out.scratch(n); });
  DeviceArray<double> y0(static_cast<std::size_t>(Model::dimension * ring_count), ctx.stream),
      params(static_cast<std::size_t>(NC * ring_count), ctx.stream),
      periods(first.section_periods.empty() ? 0 : static_cast<std::size_t>(ring_count), ctx.stream);
  v.y0 = y0.get();
  v.params = params.get();
  v.section_periods = first.section_periods.empty() ? nullptr : periods.get();
  DeviceArray<unsigned long long> next(1, ctx.stream), finished(static_cast<std::size_t>(slots), ctx.stream);
  check_cuda(cudaMemsetAsync(next.get(), 0, sizeof(unsigned long long), ctx.stream), "cudaMemsetAsync");
  check_cuda(cudaMemsetAsync(finished.get(), 0, sizeof(unsigned long long) * static_cast<std::size_t>(slots), ctx.stream), "cudaMemsetAsync");
  check_cuda(cudaStreamSynchronize(ctx.stream), "tile ring set-up");

  cudaStream_t copies = nullptr;
  check_cuda(cudaStreamCreateWithFlags(&copies, cudaStreamNonBlocking), "cudaStreamCreate");
  struct StreamGuard {
    cudaStream_t s;
    ~StreamGuard() { cudaStreamDestroy(s); }
  } copies_guard{copies};
  // One tile's inputs and outputs at a time, staged in pinned memory.
  PinnedBytes inputs_staging(sizeof(double) * static_cast<std::size_t>(capacity) * (Model::dimension + NC + 1)),
      outputs_staging(per_problem * static_cast<std::size_t>(capacity));
  RingControl control(slots, ctx.stream, copies);  // declared after the storage: destroyed (kernel awaited) first
  TileRing ring;
  control.point(ring);
  ring.next = next.get();
  ring.finished = finished.get();
  ring.slot_capacity = capacity;

  // One kernel for the whole stream: as many blocks as the GPU holds.
  const Transient transient = v.convergence ? Transient::early_stop : Transient::fixed;
  const void* kernel = kernels.ring(transient, ctx.device);
  const long long resident = ctx.resident_blocks(kernel);
  Protocol protocol = first.protocol;
  SolverSettings<Model::dimension> settings = batch_settings<Model>(first);
  void* arguments[] = {&v, &protocol, &settings, &ring};
  check_cuda(cudaLaunchKernel(kernel, dim3(static_cast<unsigned>(resident)), dim3(threads_per_block), arguments, 0, ctx.stream),
             "batch kernel launch (tile ring)");

  struct Flight {
    long long slot, tag;
    BatchRequest rq;
    std::chrono::steady_clock::time_point published;
  };
  std::list<Flight> flights;
  std::vector<long long> free_slots;
  for (long long s = slots - 1; s >= 0; --s) free_slots.push_back(s);
  long long tiles = 0, sequence = 0;
  std::vector<double> y0_storage, coefficient_storage;
  const std::atomic<bool>* cancel = first.cancel;
  bool closed = false, cancelled = false, kernel_ended = false;
  auto publish = [&](BatchRequest&& rq, long long tag) {
    const long long slot = free_slots.back();
    free_slots.pop_back();
    const std::vector<double>& y0_host = initial_states<Model>(rq, y0_storage);
    const std::vector<double>& coefficients = coefficient_rows<Model>(rq.params, rq.count, coefficient_storage);
    const long long offset = slot * capacity;
    char* staging = inputs_staging.get();
    const auto upload = [&](double* ring_rows, const std::vector<double>& rows, long long n_rows) {
      const TileRows layout{ring_count, offset, rq.count, n_rows, sizeof(double)};
      upload_rows(ring_rows, layout, rows.data(), staging, copies);
      staging += layout.all();
    };
    upload(y0.get(), y0_host, Model::dimension);
    upload(params.get(), coefficients, NC);
    if (v.section_periods) upload(periods.get(), rq.section_periods, 1);
    control.publish(tiles++, slot, sequence, rq.count);  // after the inputs on `copies`; synchronises it
    sequence += rq.count;
    flights.push_back(Flight{slot, tag, std::move(rq), std::chrono::steady_clock::now()});
  };
  auto refill = [&] {
    while (!closed && !free_slots.empty()) {
      BatchRequest rq;
      long long tag = 0;
      if (!stream.next(rq, tag)) {
        closed = true;
        control.close();
      } else if (rq.count > capacity) {
        throw std::runtime_error("tile ring: a batch of " + std::to_string(rq.count) + " problems, more than the stream's largest (" +
                                 std::to_string(capacity) + ")");
      } else {
        publish(std::move(rq), tag);
      }
    }
  };
  publish(std::move(first), first_tag);
  refill();

  struct Ready {
    Flight flight;
    BatchResult result;
  };
  while (!flights.empty()) {
    // The complete tiles' outputs first, their slots refilled, and only then handed on (the
    // stream's done may wait for the writer): the GPU gets its next tiles without waiting.
    std::vector<Ready> ready;
    for (auto it = flights.begin(); it != flights.end();) {
      if (!control.take_complete(it->slot)) {
        ++it;
        continue;
      }
      BatchResult r;
      const BatchView host = layout_batch<Model>(
          it->rq, r,
          [](auto& vec, long long n) {
            assign_in_huge_pages(vec, static_cast<std::size_t>(n));
            return vec.data();
          },
          [](long long) { return static_cast<double*>(nullptr); });
      for (const OutputSpec& o : output_table) {
        const int k = static_cast<int>(o.output);
        if (!v.out.pointers[k] || !host.out.pointers[k]) continue;
        const std::size_t bytes = o.element == Element::i32 ? sizeof(int) : sizeof(double);
        const long long rows = static_cast<long long>(r.size(o.output)) / std::max(1LL, it->rq.count);
        download_rows(v.out.pointers[k], TileRows{ring_count, it->slot * capacity, it->rq.count, rows, bytes}, host.out.pointers[k],
                      outputs_staging.get(), copies);
      }
      free_slots.push_back(it->slot);
      ready.push_back(Ready{std::move(*it), std::move(r)});
      it = flights.erase(it);
    }
    if (!ready.empty()) {
      refill();
      for (Ready& d : ready) {
        d.result.kernel_seconds = seconds_since(d.flight.published);
        stream.done(d.flight.tag, std::move(d.flight.rq), std::move(d.result), d.result.kernel_seconds);
      }
      continue;
    }
    const cudaError_t state = cudaStreamQuery(ctx.stream);
    if (state != cudaErrorNotReady) {
      check_cuda(state, "batch kernel (tile ring)");
      // Tiles that completed after the sweep above, as the kernel ended: their flags are all
      // set now, so one more sweep takes them before any tile is called incomplete.
      if (!kernel_ended) {
        kernel_ended = true;
        continue;
      }
      if (!cancelled) throw std::runtime_error("tile ring: the kernel ended with " + std::to_string(flights.size()) + " tile(s) incomplete");
      break;  // cancelled: the tiles in flight are abandoned
    }
    if (cancel && cancel->load() && !cancelled) {
      cancelled = closed = true;
      control.cancel();
    }
    std::this_thread::sleep_for(std::chrono::microseconds(250));
  }
  if (!closed) control.close();
  check_cuda(cudaStreamSynchronize(ctx.stream), "batch kernel (tile ring)");
  for (Flight& f : flights) stream.done(f.tag, std::move(f.rq), BatchResult{}, seconds_since(f.published));
}

}  // namespace odeatlas

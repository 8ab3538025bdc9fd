// Large host buffers of a tile in transparent huge pages: on a virtual machine each first touch
// of a 4 KiB page costs microseconds, so a tile's arrays (80 MB of parameters and states for the
// 1024 x 1024 PRV scan) took longer to fault in than to fill (docs/performance.md).
#pragma once

#include <cstddef>
#include <vector>

namespace odeatlas {

/// Asks the kernel to back the 2 MiB-aligned part of [p, p + bytes) with transparent huge pages
/// (Linux madvise MADV_HUGEPAGE; a no-op for small ranges, elsewhere, or where the machine
/// has them off). Must come before the range is first touched.
void advise_huge_pages(void* p, std::size_t bytes);

/// v is left empty with room for n elements; storage it newly allocates is advised into huge
/// pages before anything is written to it.
template <class T>
void clear_with_room_in_huge_pages(std::vector<T>& v, std::size_t n) {
  v.clear();
  if (n > v.capacity()) {
    std::vector<T>().swap(v);
    v.reserve(n);
    advise_huge_pages(v.data(), n * sizeof(T));
  }
}

/// v becomes n copies of value, in huge pages where it needs new storage.
template <class T>
void assign_in_huge_pages(std::vector<T>& v, std::size_t n, const T& value = T{}) {
  clear_with_room_in_huge_pages(v, n);
  v.assign(n, value);
}

}  // namespace odeatlas

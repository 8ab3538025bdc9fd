// The MPI ranks of a run (see ranks.hpp).
#include "src/run/ranks.hpp"

#include <algorithm>

namespace odeatlas {

Ranks discover_ranks() {
  Ranks r;
  MPI_Comm_rank(r.world, &r.rank);
  MPI_Comm_size(r.world, &r.size);
  MPI_Comm node;
  MPI_Comm_split_type(r.world, MPI_COMM_TYPE_SHARED, r.rank, MPI_INFO_NULL, &node);
  MPI_Comm_rank(node, &r.local_rank);
  MPI_Comm_size(node, &r.local_size);
  MPI_Comm_free(&node);
  return r;
}

namespace {

template <class Vector>
void broadcast(Vector& v, MPI_Datatype type, MPI_Comm comm) {
  long long n = static_cast<long long>(v.size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, comm);
  v.resize(static_cast<std::size_t>(n));
  // In pieces below INT_MAX elements: MPI counts are ints.
  constexpr long long piece = 1LL << 30;
  for (long long at = 0; at < n; at += piece)
    MPI_Bcast(v.data() + at, static_cast<int>(std::min(piece, n - at)), type, 0, comm);
}

}  // namespace

void broadcast_string(std::string& s, MPI_Comm comm) { broadcast(s, MPI_CHAR, comm); }
void broadcast_longs(std::vector<long long>& v, MPI_Comm comm) { broadcast(v, MPI_LONG_LONG, comm); }
void broadcast_bytes(std::vector<unsigned char>& v, MPI_Comm comm) { broadcast(v, MPI_UNSIGNED_CHAR, comm); }

}  // namespace odeatlas

// The MPI ranks of a run: this rank's place in the world and on its node, and what rank 0
// decides handed to every rank.
#pragma once

#include <mpi.h>

#include <string>
#include <vector>

namespace odeatlas {

struct Ranks {
  MPI_Comm world = MPI_COMM_WORLD;
  int rank = 0, size = 1, local_rank = 0, local_size = 1;
};

Ranks discover_ranks();

/// Rank 0's value on every rank.
void broadcast_string(std::string& s, MPI_Comm comm);
void broadcast_longs(std::vector<long long>& v, MPI_Comm comm);
void broadcast_bytes(std::vector<unsigned char>& v, MPI_Comm comm);

}  // namespace odeatlas

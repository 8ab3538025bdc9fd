#include "src/run/mpi_start.hpp"

#include <mpi.h>

#include <cstdlib>
#include <initializer_list>

namespace odeatlas {

bool started_by_mpi_launcher() {
  // Open MPI's mpirun, PMIx (mpirun of Open MPI 5, srun --mpi=pmix), PMI-1/2 (srun --mpi=pmi2, MPICH).
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE", "PMI_FD"})
    if (std::getenv(name)) return true;
  return false;
}

int start_mpi() {
  if (!started_by_mpi_launcher()) {
    // A singleton of Open MPI otherwise forks an orted and probes every transport (UCX, libfabric)
    // for peers it can never have; MPI_Comm_spawn, which needs the orted, is not used here.
    // overwrite = 0: what the user set stays.
    setenv("OMPI_MCA_ess_singleton_isolated", "1", 0);
    setenv("OMPI_MCA_pml", "ob1", 0);
    setenv("OMPI_MCA_btl", "self", 0);
    // Isolated singletons share one job session folder (jf.0/1): the shared-file-pointer files
    // that ompio's "sm" component puts there at every MPI_File_open collide with another
    // singleton's, and vanish when that one finalizes (two runs started together: "unable to
    // open file for mmap"). odeatlas uses no shared file pointers.
    setenv("OMPI_MCA_sharedfp", "individual", 0);
  }
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_MULTIPLE, &provided);
  return provided;
}

}  // namespace odeatlas

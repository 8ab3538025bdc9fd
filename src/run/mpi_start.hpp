#pragma once

namespace odeatlas {

/// Whether this process was started by a launcher (mpirun, or srun with PMI/PMIx), that is,
/// may be one rank of several. Otherwise it is an MPI singleton: the only rank there is.
bool started_by_mpi_launcher();

/// Starts MPI with MPI_THREAD_MULTIPLE and returns the thread level provided. A singleton is
/// started without its default side process and network probing (Open MPI's isolated singleton,
/// only the self transport): about 0.4 s less before the first problem, which is most of a
/// short run's time. Settings the user has put in the environment win.
int start_mpi();

}  // namespace odeatlas

// What world.cpp and work_queue.cpp share of MPI (only with CSRO_HAVE_MPI): one lock around every
// MPI call, so worker threads of one rank may talk to rank 0 at once under MPI_THREAD_SERIALIZED,
// and waiting by polling with sleeps instead of Open MPI's busy-polling blocking calls.
#pragma once

// MPI's C API only: Open MPI's deprecated C++ bindings would need libmpi_cxx
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <chrono>
#include <mutex>
#include <thread>

#include <mpi.h>

namespace csro::dist::link {

std::mutex& mpi_mutex();

// Calls `ready()` under the MPI lock until it returns true, sleeping 1 ms between calls with the
// lock released (a unit of work lasts seconds; 1 ms of latency per hand-out is nothing).
template <class Ready>
void poll(Ready ready) {
  for (;;) {
    {
      std::lock_guard lock(mpi_mutex());
      if (ready()) return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

// Completes a non-blocking request by polling.
inline void wait(MPI_Request& request) {
  poll([&] {
    int done = 0;
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    return done != 0;
  });
}

}  // namespace csro::dist::link

// The processes of one csro command: this one alone, or the ranks of an MPI job
// (`mpirun -np N csro ...`, Open MPI). Rank 0 owns the directory layout and the summaries; the
// other ranks only run units of work (engine/dist/work_queue.hpp) and write those units' files.
//
// MPI is initialised only when an MPI launcher started the process, so without mpirun the binary
// behaves exactly as one built without MPI. Every collective below waits by polling a
// non-blocking request with short sleeps: an idle rank must not spin a core that a busy one
// needs (Open MPI's blocking calls busy-poll).
//
// Failures. An exception that every rank has been told of (by the helpers below or run_units)
// ends all ranks normally; each rank that had no error of its own throws Stopped, which main()
// reports in one note on rank 0. Any other exception on a distributed path would leave the other
// ranks waiting in a collective, so main() aborts the job for it (abort_job) unless the command
// has declared its collectives over (collectives_done).
#pragma once

#include <exception>
#include <functional>
#include <stdexcept>
#include <string>

namespace csro::dist {

// Whether this build has Open MPI (CMake option CSRO_WITH_MPI, on where libopenmpi-dev is found).
bool built_with_mpi() noexcept;

struct World {
  int rank = 0;
  int size = 1;
};
const World& world() noexcept;
inline bool distributed() noexcept {
  return world().size > 1;
}
inline bool is_root() noexcept {
  return world().rank == 0;
}

// The ranks an MPI launcher says this process has (OMPI_COMM_WORLD_SIZE, PMI_SIZE), 1 if none.
int launcher_size() noexcept;

// For main(): joins the MPI job when a launcher started the process; the destructor waits for
// every rank (polling), then finalises MPI. Throws std::runtime_error when mpirun started a build
// without MPI (every rank would otherwise run the whole command on its own).
class Session {
 public:
  Session(int& argc, char**& argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

// Thrown on a rank whose own work was fine when another rank failed; that rank reports the error.
// exit_code is the failing rank's, so mpirun's exit code is the same whichever rank it reports.
class Stopped : public std::runtime_error {
 public:
  Stopped(const std::string& what, int exit_code)
      : std::runtime_error(what), exit_code_(exit_code) {}
  int exit_code() const noexcept { return exit_code_; }

 private:
  int exit_code_;
};

// The exit code main() gives an exception: a csro::Error's own, 1 for any other.
int exit_code_of(const std::exception_ptr& e) noexcept;

// Collective. Every rank runs `check`; if any throws, the lowest such rank rethrows its exception
// and every other rank throws Stopped. For the checks of a command's input, which fail alike on
// every rank: one error is printed, not one per rank.
void check_on_every_rank(const std::function<void()>& check);

// Collective. Rank 0 runs `decide` and every rank gets its result. If it throws, rank 0 rethrows
// and every other rank throws Stopped.
std::string decide_on_root(const std::function<std::string()>& decide);

// Rank 0's value of `text` on every rank (collective).
std::string broadcast(const std::string& text);

// The command runs no collective from here on (every rank calls it at the same point), so an
// exception may end a rank normally: the others wait for it only in Session's final barrier.
void collectives_done() noexcept;

// True when the exception being handled can end this rank normally (see the header comment).
bool exit_is_safe() noexcept;

// Ends every rank of the job at once (MPI_Abort); std::exit(code) when not distributed.
[[noreturn]] void abort_job(int code) noexcept;

// Marks the current failure as known to every rank (for work_queue.cpp).
void failure_shared() noexcept;

}  // namespace csro::dist

#include "engine/dist/world.hpp"

#include <atomic>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <utility>

#include "engine/core/error.hpp"

#if CSRO_HAVE_MPI
#include "engine/dist/mpi_link.hpp"
#endif

namespace csro::dist {
namespace {

World g_world;
#if CSRO_HAVE_MPI
bool g_mpi_initialised = false;
#endif
std::atomic<bool> g_failure_shared{false};
std::atomic<bool> g_collectives_done{false};

int env_int(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::atoi(v) : 0;
}

}  // namespace

bool built_with_mpi() noexcept {
  return CSRO_HAVE_MPI != 0;
}

const World& world() noexcept {
  return g_world;
}

int launcher_size() noexcept {
  // Open MPI's mpirun, and the PMI of Slurm's srun / MPICH's hydra
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const int n = env_int(name); n > 0) return n;
  return 1;
}

#if CSRO_HAVE_MPI

namespace link {
std::mutex& mpi_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace link

Session::Session(int& argc, char**& argv) {
  if (launcher_size() <= 1 && std::getenv("OMPI_COMM_WORLD_RANK") == nullptr) return;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
  g_mpi_initialised = true;
  if (provided < MPI_THREAD_SERIALIZED) {
    std::fprintf(stderr,
                 "csro: error: this MPI library gives thread level %d; csro needs "
                 "MPI_THREAD_SERIALIZED (%d)\n",
                 provided, MPI_THREAD_SERIALIZED);
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &g_world.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_world.size);
}

Session::~Session() {
  if (!g_mpi_initialised) return;
  // a rank done early waits here while the others finish; MPI_Finalize itself then returns at once
  MPI_Request r;
  {
    std::lock_guard lock(link::mpi_mutex());
    MPI_Ibarrier(MPI_COMM_WORLD, &r);
  }
  link::wait(r);
  MPI_Finalize();
}

namespace {

// Collective: the lowest rank whose `failed` is true (INT_MAX when none is) and its exit code.
std::pair<int, int> lowest_failed_rank(bool failed, int exit_code) {
  struct {
    int rank, code;
  } mine{failed ? g_world.rank : INT_MAX, exit_code}, lowest{};
  MPI_Request r;
  {
    std::lock_guard lock(link::mpi_mutex());
    MPI_Iallreduce(&mine, &lowest, 1, MPI_2INT, MPI_MINLOC, MPI_COMM_WORLD, &r);
  }
  link::wait(r);
  return {lowest.rank, lowest.code};
}

}  // namespace

std::string broadcast(const std::string& text) {
  if (!distributed()) return text;
  std::int64_t size = static_cast<std::int64_t>(text.size());
  MPI_Request r;
  {
    std::lock_guard lock(link::mpi_mutex());
    MPI_Ibcast(&size, 1, MPI_INT64_T, 0, MPI_COMM_WORLD, &r);
  }
  link::wait(r);
  std::string out = is_root() ? text : std::string(static_cast<std::size_t>(size), '\0');
  if (size > 0) {
    {
      std::lock_guard lock(link::mpi_mutex());
      MPI_Ibcast(out.data(), static_cast<int>(size), MPI_CHAR, 0, MPI_COMM_WORLD, &r);
    }
    link::wait(r);
  }
  return out;
}

[[noreturn]] void abort_job(int code) noexcept {
  if (g_mpi_initialised) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

#else  // without MPI: one process

Session::Session(int&, char**&) {
  if (const int n = launcher_size(); n > 1)
    throw std::runtime_error(
        "an MPI launcher started this csro with " + std::to_string(n) +
        " ranks, but it was built without MPI (CSRO_WITH_MPI=OFF, or libopenmpi-dev was not "
        "installed when it was configured): every rank would run the whole command. Rebuild "
        "after ./setup.sh, or run it without mpirun");
}
Session::~Session() = default;

namespace {
std::pair<int, int> lowest_failed_rank(bool failed, int exit_code) {
  return {failed ? 0 : INT_MAX, exit_code};
}
}  // namespace

std::string broadcast(const std::string& text) {
  return text;
}

[[noreturn]] void abort_job(int code) noexcept {
  std::exit(code);
}

#endif

void check_on_every_rank(const std::function<void()>& check) {
  std::exception_ptr error;
  try {
    check();
  } catch (...) {
    error = std::current_exception();
  }
  if (!distributed()) {
    if (error) std::rethrow_exception(error);
    return;
  }
  const auto [lowest, code] = lowest_failed_rank(error != nullptr, error ? exit_code_of(error) : 0);
  if (lowest == INT_MAX) return;
  failure_shared();
  if (lowest == g_world.rank) std::rethrow_exception(error);
  throw Stopped("rank " + std::to_string(lowest) + " found an error in the input (reported above)",
                code);
}

std::string decide_on_root(const std::function<std::string()>& decide) {
  std::string result;
  std::exception_ptr error;
  if (is_root()) {
    try {
      result = decide();
    } catch (...) {
      error = std::current_exception();
    }
  }
  if (!distributed()) {
    if (error) std::rethrow_exception(error);
    return result;
  }
  // the verdict travels ahead of the result: '0', or rank 0's exit code (1 to 9) when it failed
  const std::string message =
      broadcast(error ? std::to_string(exit_code_of(error) % 10) : "0" + result);
  if (message[0] == '0') return message.substr(1);
  failure_shared();
  if (is_root()) std::rethrow_exception(error);
  throw Stopped("rank 0 stopped the command (its error is above)", message[0] - '0');
}

int exit_code_of(const std::exception_ptr& e) noexcept {
  try {
    std::rethrow_exception(e);
  } catch (const Error& error) {
    return error.exit_code();
  } catch (const Stopped& stopped) {
    return stopped.exit_code();
  } catch (...) {
    return 1;
  }
}

void collectives_done() noexcept {
  g_collectives_done = true;
}

bool exit_is_safe() noexcept {
  return !distributed() || g_failure_shared || g_collectives_done;
}

void failure_shared() noexcept {
  g_failure_shared = true;
}

}  // namespace csro::dist

// Units of independent work (a behaviour agent's task, a sweep's run) spread over the worker
// threads of this process, or of every rank of an MPI job: rank 0 hands out the lowest unit not
// yet given to whichever worker asks first, so uneven units balance themselves.
//
// Determinism: a unit must compute the same whichever worker runs it (the RNG streams are keyed
// by seed, purpose and task, and each unit has its own ThreadPool), so no output depends on the
// split; only the record of who ran what (mpi_assignment.csv) does.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/thread_pool.hpp"

namespace csro::dist {

enum class Reach {
  this_process,  // the pool's threads (inside a unit of a larger job, or without mpirun)
  all_ranks,     // collective: every rank calls run_units with the same job
};

struct UnitRecord {
  std::size_t unit = 0;
  int rank = 0;                             // who ran it
  double handed_out = 0.0, finished = 0.0;  // seconds since run_units began, rank 0's clock
  std::string payload;                      // what work() returned
};

struct Job {
  std::size_t units = 0;
  std::function<std::string(std::size_t)> work;  // runs unit u; returns bytes for rank 0
  std::function<std::string(std::size_t)> name;  // "task 3": for the assignment log and errors
  // on rank 0, after each unit (serialised, in completion order; `done` counts finished units)
  std::function<void(const UnitRecord&, std::size_t done)> on_done;
};

// Runs job.work(u) once for every u in [0, job.units) on every thread of `pool` (each thread a
// worker taking one unit at a time) and, with Reach::all_ranks in an MPI job, on those of every
// rank. A unit that throws stops the handing out; the units in flight finish; then each rank that
// had a failing unit rethrows its lowest one's exception and every other rank throws Stopped.
// Returns, on rank 0, every unit's record in unit order; on other ranks, nothing.
std::vector<UnitRecord> run_units(const Job& job, ThreadPool& pool, Reach reach);

// "unit,name,rank,handed_out_s,finished_s" rows, the assignment log a distributed stage writes.
std::string assignment_csv(const Job& job, const std::vector<UnitRecord>& records);

}  // namespace csro::dist

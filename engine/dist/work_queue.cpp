#include "engine/dist/work_queue.hpp"

#include <chrono>
#include <cstdint>
#include <cstring>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "engine/dist/world.hpp"

#if CSRO_HAVE_MPI
#include "engine/dist/mpi_link.hpp"
#endif

namespace csro::dist {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::int64_t kNone = -1;

// The hand-out state; lives on rank 0 (or in the one process). Every member under `mutex`.
class Queue {
 public:
  explicit Queue(const Job& job) : job_(job), records_(job.units), start_(Clock::now()) {}

  std::optional<std::size_t> hand_out(int rank) {
    std::lock_guard lock(mutex_);
    if (stopped_ || next_ >= job_.units) return std::nullopt;
    UnitRecord& r = records_[next_];
    r.unit = next_;
    r.rank = rank;
    r.handed_out = seconds();
    return next_++;
  }

  void finish(std::size_t unit, std::string payload) {
    std::lock_guard lock(mutex_);
    UnitRecord& r = records_[unit];
    r.finished = seconds();
    r.payload = std::move(payload);
    ++done_;
    if (job_.on_done) job_.on_done(r, done_);
  }

  void fail(std::size_t unit, int rank, int exit_code) {
    std::lock_guard lock(mutex_);
    stopped_ = true;
    if (!failed_ || unit < failed_->unit) failed_ = Failure{unit, rank, exit_code};
  }

  struct Failure {
    std::size_t unit;
    int rank, exit_code;
  };
  // the lowest failing unit, once every worker has ended
  std::optional<Failure> failed() const { return failed_; }
  std::vector<UnitRecord> take_records() { return std::move(records_); }

 private:
  double seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

  const Job& job_;
  std::mutex mutex_;
  std::vector<UnitRecord> records_;
  std::size_t next_ = 0, done_ = 0;
  bool stopped_ = false;
  std::optional<Failure> failed_;
  Clock::time_point start_;
};

// The exceptions of this rank's own failing units, by unit.
class Failures {
 public:
  void add(std::size_t unit, std::exception_ptr e) {
    std::lock_guard lock(mutex_);
    by_unit_.emplace(unit, std::move(e));
  }
  std::exception_ptr lowest() const {
    return by_unit_.empty() ? nullptr : by_unit_.begin()->second;
  }

 private:
  std::mutex mutex_;
  std::map<std::size_t, std::exception_ptr> by_unit_;
};

// One worker of rank 0 (or of the one process): takes units straight from the queue.
void local_worker(const Job& job, Queue& queue, Failures& failures) {
  while (const std::optional<std::size_t> u = queue.hand_out(world().rank)) {
    try {
      queue.finish(*u, job.work(*u));
    } catch (...) {
      failures.add(*u, std::current_exception());
      queue.fail(*u, world().rank, exit_code_of(std::current_exception()));
    }
  }
}

#if CSRO_HAVE_MPI

// Messages: a worker's request to rank 0 is [worker, finished unit or kNone, 0 or the failed
// unit's exit code] as int64 followed by the finished unit's payload; rank 0 answers on kReplyTag +
// worker with the next unit or kNone (no more: the worker ends).
constexpr int kRequestTag = 7001, kReplyTag = 7100;
constexpr std::size_t kHeader = 3 * sizeof(std::int64_t);

void send_request(int worker, std::int64_t unit, int failed_code, const std::string& payload) {
  std::string message(kHeader + payload.size(), '\0');
  const std::int64_t header[3] = {worker, unit, failed_code};
  std::memcpy(message.data(), header, kHeader);
  std::memcpy(message.data() + kHeader, payload.data(), payload.size());
  MPI_Request r;
  {
    std::lock_guard lock(link::mpi_mutex());
    MPI_Isend(message.data(), static_cast<int>(message.size()), MPI_BYTE, 0, kRequestTag,
              MPI_COMM_WORLD, &r);
  }
  link::wait(r);
}

std::int64_t receive_reply(int worker) {
  std::int64_t unit = kNone;
  MPI_Request r;
  {
    std::lock_guard lock(link::mpi_mutex());
    MPI_Irecv(&unit, 1, MPI_INT64_T, 0, kReplyTag + worker, MPI_COMM_WORLD, &r);
  }
  link::wait(r);
  return unit;
}

// One worker thread of a rank > 0: asks rank 0 for units, reporting each finished one.
void remote_worker(const Job& job, int worker, Failures& failures) {
  std::int64_t finished = kNone;
  int failed_code = 0;
  std::string payload;
  for (;;) {
    send_request(worker, finished, failed_code, payload);
    const std::int64_t u = receive_reply(worker);
    if (u == kNone) return;
    const auto unit = static_cast<std::size_t>(u);
    payload.clear();
    failed_code = 0;
    try {
      payload = job.work(unit);
    } catch (...) {
      failures.add(unit, std::current_exception());
      failed_code = exit_code_of(std::current_exception());
    }
    finished = u;
  }
}

// Rank 0's message loop: serves requests until every remote worker has been told "no more".
void coordinate(Queue& queue, std::int64_t remote_workers) {
  std::string message;
  while (remote_workers > 0) {
    MPI_Status status;
    link::poll([&] {
      int flag = 0;
      MPI_Iprobe(MPI_ANY_SOURCE, kRequestTag, MPI_COMM_WORLD, &flag, &status);
      if (flag == 0) return false;
      int bytes = 0;
      MPI_Get_count(&status, MPI_BYTE, &bytes);
      message.resize(static_cast<std::size_t>(bytes));
      MPI_Recv(message.data(), bytes, MPI_BYTE, status.MPI_SOURCE, kRequestTag, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
      return true;
    });
    std::int64_t header[3];
    std::memcpy(header, message.data(), kHeader);
    const int source = status.MPI_SOURCE;
    if (header[1] != kNone) {
      const auto unit = static_cast<std::size_t>(header[1]);
      if (header[2] != 0)
        queue.fail(unit, source, static_cast<int>(header[2]));
      else
        queue.finish(unit, message.substr(kHeader));
    }
    const std::optional<std::size_t> next = queue.hand_out(source);
    const std::int64_t reply = next ? static_cast<std::int64_t>(*next) : kNone;
    if (!next) --remote_workers;
    std::lock_guard lock(link::mpi_mutex());
    MPI_Send(&reply, 1, MPI_INT64_T, source, kReplyTag + static_cast<int>(header[0]),
             MPI_COMM_WORLD);
  }
}

std::int64_t sum_over_ranks(std::int64_t mine) {
  std::int64_t total = 0;
  MPI_Request r;
  {
    std::lock_guard lock(link::mpi_mutex());
    MPI_Iallreduce(&mine, &total, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD, &r);
  }
  link::wait(r);
  return total;
}

#endif

}  // namespace

std::vector<UnitRecord> run_units(const Job& job, ThreadPool& pool, Reach reach) {
  const bool spread = reach == Reach::all_ranks && distributed();
  Failures failures;
  std::optional<Queue> queue;
  if (!spread || is_root()) queue.emplace(job);

  const auto workers = static_cast<std::size_t>(pool.threads());
  if (!spread) {
    auto body = [&](std::size_t, std::size_t) { local_worker(job, *queue, failures); };
    pool.parallel_for(workers, 1, body);
  } else {
#if CSRO_HAVE_MPI
    const std::int64_t remote = sum_over_ranks(is_root() ? 0 : static_cast<std::int64_t>(workers));
    if (is_root()) {
      std::thread coordinator([&] { coordinate(*queue, remote); });
      auto body = [&](std::size_t, std::size_t) { local_worker(job, *queue, failures); };
      pool.parallel_for(workers, 1, body);
      coordinator.join();
    } else {
      auto body = [&](std::size_t b, std::size_t) {
        remote_worker(job, static_cast<int>(b), failures);
      };
      pool.parallel_for(workers, 1, body);
    }
#endif
  }

  // every rank learns of the lowest failing unit from rank 0
  std::string verdict;
  if (queue && queue->failed())
    verdict = fmt::format("{} {} {}", queue->failed()->unit, queue->failed()->rank,
                          queue->failed()->exit_code);
  if (spread) verdict = broadcast(verdict);
  if (!verdict.empty()) {
    if (spread) failure_shared();
    if (const std::exception_ptr mine = failures.lowest()) std::rethrow_exception(mine);
    std::size_t unit = 0;
    int rank = 0, code = 1;
    std::sscanf(verdict.c_str(), "%zu %d %d", &unit, &rank, &code);
    throw Stopped(fmt::format("stopped: {} failed on rank {} (its error is above)",
                              job.name ? job.name(unit) : fmt::format("unit {}", unit), rank),
                  code);
  }
  return queue ? queue->take_records() : std::vector<UnitRecord>{};
}

std::string assignment_csv(const Job& job, const std::vector<UnitRecord>& records) {
  std::string csv = "unit,name,rank,handed_out_s,finished_s\n";
  for (const UnitRecord& r : records)
    csv +=
        fmt::format("{},{},{},{:.3f},{:.3f}\n", r.unit, job.name ? job.name(r.unit) : std::string(),
                    r.rank, r.handed_out, r.finished);
  return csv;
}

}  // namespace csro::dist

// A fixed pool of workers with one primitive: parallel_for over a partition that depends only on
// the problem (item count and grain), never on the thread count.
//
// Chunk c covers items [c*grain, min(n, (c+1)*grain)). Threads claim chunks in any order, so a
// result is thread-count independent as long as each chunk writes only its own outputs; a
// reduction keeps one partial per chunk and combines the partials in chunk order afterwards
// (see tests/engine/test_thread_pool.cpp). The calling thread works too, so ThreadPool(1) runs
// everything inline. parallel_for takes a non-owning callable reference and allocates nothing.
//
// Profiling (core/profile.hpp): a parallel_for that runs on more than one thread (more than one
// chunk on a pool with workers) is one pool.parallel_for call, timed whole, and one
// pool.barrier_wait (the caller's wait for the others after its own chunks); one that runs inline
// is a plain call and counts as neither. The workers record into the profile of the thread that
// called parallel_for.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

namespace csro {

namespace profile {
class Profile;
}

// A non-owning reference to a callable void(std::size_t begin, std::size_t end).
class RangeFn {
 public:
  template <class F, class = std::enable_if_t<!std::is_same_v<std::decay_t<F>, RangeFn>>>
  RangeFn(F& f) noexcept  // NOLINT: implicit by design
      : obj_(static_cast<void*>(&f)),
        call_([](void* o, std::size_t b, std::size_t e) { (*static_cast<F*>(o))(b, e); }) {}
  void operator()(std::size_t b, std::size_t e) const { call_(obj_, b, e); }

 private:
  void* obj_;
  void (*call_)(void*, std::size_t, std::size_t);
};

class ThreadPool {
 public:
  // threads >= 1: the caller plus threads-1 workers.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const noexcept { return static_cast<int>(workers_.size()) + 1; }

  static std::size_t chunk_count(std::size_t n, std::size_t grain) noexcept {
    return grain == 0 ? 0 : (n + grain - 1) / grain;
  }

  // Calls fn(begin, end) for every chunk; returns when all are done. Not reentrant: fn must not
  // call parallel_for on the same pool.
  template <class F>
  void parallel_for(std::size_t n, std::size_t grain, F&& fn) {
    run(n, grain, RangeFn(fn));
  }

  // Independent tasks, each a callable void(ThreadPool& inner), every one run whole on one thread
  // when the pool has no more threads than tasks: one barrier for them all, where each of their
  // parallel_fors would be one (a B = 256 critic step has 10-30 us of work per barrier). A task's
  // parallel_fors run inline on `inner`, over the same fixed partition, so the bytes are those of
  // any thread count. With more threads than tasks they run one after another on this pool, each
  // spread over every thread. Tasks must write disjoint memory and must not use this pool.
  template <class... F>
  void fork(F&&... tasks) {
    constexpr std::size_t n = sizeof...(F);
    if (threads() == 1 || static_cast<std::size_t>(threads()) > n) {
      (static_cast<void>(tasks(*this)), ...);
      return;
    }
    auto task = [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        std::size_t k = 0;
        ((k++ == i ? static_cast<void>(tasks(serial())) : void()), ...);
      }
    };
    run(n, 1, RangeFn(task));
  }
  // A shared ThreadPool(1) for tasks: its inline path reads no mutable state, so any number of
  // threads may use it at once.
  static ThreadPool& serial() noexcept;

 private:
  void run(std::size_t n, std::size_t grain, RangeFn fn);
  void work_chunks(bool worker);  // worker: adopt the job's profile before its first chunk
  void worker_loop();

  std::vector<std::thread> workers_;
  // the current job
  RangeFn* job_ = nullptr;
  std::size_t job_n_ = 0, job_grain_ = 0, job_chunks_ = 0;
  profile::Profile* job_profile_ = nullptr;  // the caller's (profile::current()), for the workers
  std::atomic<std::size_t> next_chunk_{0};
  std::atomic<std::size_t> chunks_done_{0};
  std::atomic<std::uint64_t> epoch_{0};  // bumped to publish a job; workers wait on it
  std::atomic<int> busy_workers_{0};
  std::atomic<bool> stop_{false};
};

}  // namespace csro

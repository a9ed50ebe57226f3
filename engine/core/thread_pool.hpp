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

#include "engine/core/thread_pool.hpp"

#include <immintrin.h>

#include "engine/core/fatal.hpp"
#include "engine/core/profile.hpp"

namespace csro {
namespace {
// Spin this many pauses before sleeping on the futex: a training step publishes jobs every few
// microseconds, and a futex wake costs more than that.
constexpr int kSpins = 1 << 14;

// Waits for `done()` by spinning; past a short spin it yields the core, so an oversubscribed
// machine (other processes, more threads than cores) still makes progress.
template <class Done>
void spin_until(Done done) {
  for (int i = 0; !done(); ++i) {
    if (i < 2048)
      _mm_pause();
    else
      std::this_thread::yield();
  }
}
}  // namespace

ThreadPool::ThreadPool(int threads) {
  if (threads < 1) fatal("ThreadPool: thread count must be >= 1, got %d", threads);
  workers_.reserve(static_cast<std::size_t>(threads - 1));
  for (int i = 0; i < threads - 1; ++i) workers_.emplace_back([this] { worker_loop(); });
}

ThreadPool& ThreadPool::serial() noexcept {
  static ThreadPool pool(1);
  return pool;
}

ThreadPool::~ThreadPool() {
  stop_.store(true);
  epoch_.fetch_add(1);
  epoch_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::work_chunks(bool worker) {
  for (bool adopted = !worker;;) {
    const std::size_t c = next_chunk_.fetch_add(1, std::memory_order_relaxed);
    if (c >= job_chunks_) break;
    // only once it holds a chunk: until that chunk is done the caller waits in run(), so its
    // profile is alive (a worker that wakes after the job ended must not touch it)
    if (!adopted) {
      profile::adopt(job_profile_);
      adopted = true;
    }
    const std::size_t begin = c * job_grain_;
    const std::size_t end = begin + job_grain_ < job_n_ ? begin + job_grain_ : job_n_;
    (*job_)(begin, end);
    chunks_done_.fetch_add(1, std::memory_order_release);
  }
}

void ThreadPool::run(std::size_t n, std::size_t grain, RangeFn fn) {
  const std::size_t chunks = chunk_count(n, grain);
  if (chunks == 0) return;
  if (workers_.empty() || chunks == 1) {
    for (std::size_t c = 0; c < chunks; ++c) {
      const std::size_t begin = c * grain;
      fn(begin, begin + grain < n ? begin + grain : n);
    }
    return;
  }
  // a region on more than one thread (the inline ones above are plain calls)
  const profile::Scope region(profile::Counter::pool_parallel_for);
  // wait until every worker has left the previous job before reusing its fields
  spin_until([&] { return busy_workers_.load(std::memory_order_acquire) == 0; });
  job_ = &fn;
  job_n_ = n;
  job_grain_ = grain;
  job_chunks_ = chunks;
  job_profile_ = profile::current();
  chunks_done_.store(0, std::memory_order_relaxed);
  next_chunk_.store(0, std::memory_order_relaxed);
  busy_workers_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
  epoch_.fetch_add(1, std::memory_order_release);
  epoch_.notify_all();
  work_chunks(false);
  const profile::Scope wait(profile::Counter::pool_barrier_wait);
  spin_until([&] { return chunks_done_.load(std::memory_order_acquire) == chunks; });
}

void ThreadPool::worker_loop() {
  std::uint64_t seen = 0;
  for (;;) {
    std::uint64_t now = epoch_.load(std::memory_order_acquire);
    for (int spin = 0; now == seen && spin < kSpins; ++spin) {
      if (spin < 2048)
        _mm_pause();
      else
        std::this_thread::yield();
      now = epoch_.load(std::memory_order_acquire);
    }
    if (now == seen) {
      epoch_.wait(seen, std::memory_order_acquire);
      continue;
    }
    seen = now;
    if (stop_.load()) return;
    work_chunks(true);
    busy_workers_.fetch_sub(1, std::memory_order_release);
  }
}

}  // namespace csro

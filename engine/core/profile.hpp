// Profiling counters, cheap enough to be always on (in the spirit of Box2D's b2Profile and
// MuJoCo's mjData.timer): wall time and calls per stage of a run, per kernel family, per env step
// and per thread-pool barrier wait. Every `csro run` writes them to profile.json in its run
// directory (pipeline/stages.hpp); `csro report` shows them (report/profile_table.hpp).
//
//   profile::Profile prof;                 // set-up: every slot allocated here, once
//   const profile::Bind bound(prof);       // this thread records into prof
//   { const profile::Scope t(profile::Counter::train); ... }            // a block
//   const auto r = profile::timed(profile::Counter::env_step, [&] { return env.step(a); });
//   profile::Snapshot s = prof.snapshot();  // the sums over threads, when no thread records
//
// Per-thread slots. A Profile owns a fixed array of Slots (one Tally of calls and ticks per
// Counter, 64-byte aligned so two threads never share a cache line), allocated at construction.
// A thread records into the slot it is bound to through a thread_local pointer, so a timed call
// costs one TLS load, one branch, two time-stamp reads and two adds to memory no other thread
// writes: no atomics, no locks, no heap. A thread bound to no profile (tests, benchmarks, runs with
// CSRO_PROFILE=0) pays the TLS load and the branch only.
//
// Binding. The pipeline's thread binds itself with Bind. ThreadPool::parallel_for hands the
// caller's profile to its workers with the job (thread_pool.cpp); a worker claims a slot of that
// profile the first time it sees it (one atomic increment per thread and profile, not per call)
// and keeps it. So the workers of a pool record into the profile of whoever gave them work, and the
// concurrent runs of a sweep (each with its own pool and profile) never mix.
//
// Clock: rdtsc, not steady_clock. Ticks are turned into seconds at snapshot() with the rate
// measured against steady_clock over the profile's own life (so no TSC frequency is assumed).
// Measured on the 2-core AMD EPYC KVM guest this was written on (clocksource kvm-clock, busy
// machine, median of 9 x 2M reads, one thread): steady_clock::now() 50 ns, __rdtsc() 20 ns,
// __rdtscp() 40 ns per read; so a timed call costs about 40 ns of clock reads instead of 100,
// which matters for the batch-1 inference and the point robot's env step (a few µs and a few ns).
// rdtsc needs an invariant TSC (CPUID constant_tsc + nonstop_tsc; every x86-64 CPU of the last
// decade, and this project is x86-64 only); a negative difference (a thread moved to a core whose
// TSC lags) adds 0 ticks, never a wrapped 2^64.
//
// Counters are inclusive and may nest (a gemm inside a parallel_for inside the train stage), and
// a counter's seconds are summed over the threads that recorded it: with 2 threads the kernel
// counters can add up to twice the wall time. The stage counters run on the pipeline's thread
// and do not overlap one another. Their values are timing only: they never enter the bytes the
// determinism and golden tests pin (results.json, checkpoints, progress.csv, eval.jsonl).
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>
#include <x86intrin.h>

namespace csro::profile {

enum class Counter : std::uint8_t {
  // the stages of a run, on the pipeline's thread (pipeline/stages.hpp, pipeline/meta_run.hpp)
  collect,         // behaviour agents and datasets (0 s when the collection was already complete)
  load,            // reading the datasets and resuming from the checkpoint
  learner_stage0,  // a staged learner's stages before its steps (CORRO's CVAE, InfoNCE, ...);
  learner_stage1,  // profile.json names them after Learner::kStages
  learner_stage2,
  learner_stage3,
  train,       // the learner's gradient steps
  eval,        // meta-testing: the three protocols on every test task
  checkpoint,  // writing checkpoints/latest.ckpt
  // per call, on whichever thread makes it
  env_step,               // env.step in collection and meta-testing (timed by the engine)
  gemm_forward,           // dense forward gemms (nn/mlp_core.cpp)
  gemm_backward_data,     // gemms of the gradient with respect to a layer's input
  gemm_backward_weights,  // gemms of the weight gradients
  act_bias_backward,      // activation backward and bias-gradient column sums
  adam,                   // Adam steps
  loss,                   // the losses' functions (rl/losses, mi_losses, ...) with their kernels
  math,                   // math kernels called outside the losses (tanh-Gaussian head, exp, ...)
  pool_parallel_for,      // a parallel region run on more than one thread (thread_pool.hpp)
  pool_barrier_wait,      // the caller's wait for the other threads at a parallel region's end
  count
};
inline constexpr int kCounters = static_cast<int>(Counter::count);
inline constexpr int kLearnerStages = 4;

// learner_stage0 + s (s < kLearnerStages)
Counter learner_stage(int s) noexcept;
// "stage.collect", "kernel.gemm_forward", "env.step", "pool.barrier_wait", ...
std::string_view name(Counter c) noexcept;
// one line: what the counter times
std::string_view description(Counter c) noexcept;

struct Tally {
  std::uint64_t calls = 0;
  std::uint64_t ticks = 0;
};

struct alignas(64) Slot {
  Tally tally[kCounters];
};

class Profile;

namespace detail {
struct ThreadState {
  Slot* active = nullptr;       // where Scope records; null = not recording
  Profile* profile = nullptr;   // what parallel_for hands to the workers
  std::uint64_t cached_id = 0;  // the last profile this thread claimed a slot of, and the slot
  Slot* cached_slot = nullptr;
};
extern constinit thread_local ThreadState t_state;

inline std::uint64_t ticks() noexcept {
  return __rdtsc();
}
}  // namespace detail

// Times its own life into the calling thread's slot (nothing when the thread is not bound).
class Scope {
 public:
  explicit Scope(Counter c) noexcept : slot_(detail::t_state.active), counter_(c) {
    if (slot_ != nullptr) t0_ = detail::ticks();
  }
  ~Scope() {
    if (slot_ == nullptr) return;
    const std::uint64_t d = detail::ticks() - t0_;
    Tally& t = slot_->tally[static_cast<int>(counter_)];
    ++t.calls;
    if (static_cast<std::int64_t>(d) > 0) t.ticks += d;
  }
  Scope(const Scope&) = delete;
  Scope& operator=(const Scope&) = delete;

 private:
  Slot* slot_;
  std::uint64_t t0_ = 0;
  Counter counter_;
};

// f() timed as one call of c; returns what f returns.
template <class F>
decltype(auto) timed(Counter c, F&& f) {
  const Scope scope(c);
  return std::forward<F>(f)();
}

// What a profile holds, summed over its threads.
struct Snapshot {
  bool enabled = false;
  std::array<Tally, kCounters> tally{};
  double wall_seconds = 0;      // from the profile's construction to the snapshot
  double ticks_per_second = 0;  // the rdtsc rate measured over that span
  int threads_recorded = 0;     // threads that claimed a slot
  int threads_dropped = 0;      // threads that found every slot taken (not recorded)

  std::uint64_t calls(Counter c) const noexcept { return tally[static_cast<int>(c)].calls; }
  double seconds(Counter c) const noexcept;
};

class Profile {
 public:
  // enabled = false: Bind records nothing and the snapshot says so (CSRO_PROFILE=0). `slots`: the
  // most threads that can record (the pipeline's thread plus its pool's workers).
  explicit Profile(bool enabled = true, int slots = 64);
  Profile(const Profile&) = delete;
  Profile& operator=(const Profile&) = delete;

  bool enabled() const noexcept { return enabled_; }
  std::uint64_t id() const noexcept { return id_; }
  // A fresh slot for a thread, nullptr when all are taken (that thread is then not recorded).
  Slot* claim() noexcept;
  // The sums over every claimed slot. Call it while no thread records into this profile, e.g.
  // after the last parallel_for on its pool returned (that barrier orders the workers' writes
  // before the read).
  Snapshot snapshot() const;

 private:
  bool enabled_;
  std::uint64_t id_;
  int capacity_;
  std::unique_ptr<Slot[]> slots_;
  std::atomic<int> next_{0};
  std::atomic<int> dropped_{0};
  std::chrono::steady_clock::time_point start_;
  std::uint64_t start_ticks_;
};

// Binds the calling thread to `p` for its life (a slot is claimed once), then restores the
// thread's previous binding. A disabled profile unbinds the thread: nothing is recorded.
class Bind {
 public:
  explicit Bind(Profile& p) noexcept;
  ~Bind();
  Bind(const Bind&) = delete;
  Bind& operator=(const Bind&) = delete;

 private:
  detail::ThreadState saved_;
};

// The profile the calling thread records into (nullptr: none); ThreadPool hands it to its workers.
inline Profile* current() noexcept {
  return detail::t_state.profile;
}
// Makes the calling thread record into `p` (nullptr: stop recording), claiming a slot of it the
// first time; what a pool worker does with its job's profile. No heap, one atomic per new profile.
void adopt(Profile* p) noexcept;

// CSRO_PROFILE: unset, "" or "1" = on, "0" = off; anything else throws csro::Error naming it.
bool enabled_by_env();

// profile.json (pipeline/stages.hpp writes it, report/run_data.cpp reads it): the snapshot with
// the run's thread count, kernel variant and, for learner_stage<i>, the learner's stage names
// ("stage.<name>"; learner stages without a name are left out).
struct JsonMeta {
  int threads = 1;
  std::string kernel_variant;
  std::vector<std::string> learner_stages;
};
std::string to_json(const Snapshot& s, const JsonMeta& meta);

}  // namespace csro::profile

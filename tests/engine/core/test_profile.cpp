// The profiling counters (engine/core/profile.hpp): exact call counts on small deterministic
// workloads (a scoped timer, the nets' kernels through MlpCore, a pool's barriers), per-thread
// slots that merge, pools that record into their caller's profile, no heap on the hot path,
// CSRO_PROFILE, and profile.json.
#include <chrono>
#include <cstdlib>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.hpp"
#include "engine/core/profile.hpp"
#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "engine/nn/mlp.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

namespace profile = csro::profile;
using csro::ThreadPool;
using profile::Counter;

// every counter but the ones listed is 0 (calls and ticks)
void check_only(const profile::Snapshot& s, std::initializer_list<Counter> used) {
  for (int i = 0; i < profile::kCounters; ++i) {
    const auto c = static_cast<Counter>(i);
    bool listed = false;
    for (Counter u : used) listed = listed || u == c;
    if (listed) continue;
    CAPTURE(profile::name(c));
    CHECK(s.calls(c) == 0);
    CHECK(s.tally[static_cast<std::size_t>(i)].ticks == 0);
  }
}

// sets an environment variable for its life, then puts the old value back
class EnvVar {
 public:
  EnvVar(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value)
      ::setenv(name, value, 1);
    else
      ::unsetenv(name);
  }
  ~EnvVar() {
    if (old_)
      ::setenv(name_, old_->c_str(), 1);
    else
      ::unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("profile: a scoped timer accumulates its calls and time") {
    profile::Profile prof;
    {
      const profile::Bind bound(prof);
      CHECK(profile::current() == &prof);
      for (int i = 0; i < 3; ++i) {
        const profile::Scope t(Counter::train);
        std::this_thread::sleep_for(std::chrono::milliseconds(4));
      }
      const int r = profile::timed(Counter::eval, [] { return 7; });
      CHECK(r == 7);
    }
    CHECK(profile::current() == nullptr);  // Bind put the thread's state back
    const profile::Snapshot s = prof.snapshot();
    CHECK(s.enabled);
    CHECK(s.threads_recorded == 1);
    CHECK(s.threads_dropped == 0);
    CHECK(s.calls(Counter::train) == 3);
    CHECK(s.calls(Counter::eval) == 1);
    CHECK(s.ticks_per_second > 0);
    // three sleeps of 4 ms: at least 12 ms, and not more than the profile's whole life
    CHECK(s.seconds(Counter::train) >= 0.012 * 0.99);
    CHECK(s.seconds(Counter::train) <= s.wall_seconds * 1.01);
    CHECK(s.seconds(Counter::eval) < s.seconds(Counter::train));
    check_only(s, {Counter::train, Counter::eval});
  }

  TEST_CASE("profile: an unbound thread and a disabled profile record nothing") {
    profile::Profile prof;
    {
      const profile::Scope t(Counter::gemm_forward);  // this thread is bound to nothing
    }
    profile::Profile off(false);
    {
      const profile::Bind bound(off);
      CHECK(profile::current() == nullptr);
      const profile::Scope t(Counter::gemm_forward);
    }
    check_only(prof.snapshot(), {});
    const profile::Snapshot s = off.snapshot();
    CHECK_FALSE(s.enabled);
    CHECK(s.threads_recorded == 0);
    check_only(s, {});
    // nested binds restore the outer one
    {
      const profile::Bind outer(prof);
      {
        const profile::Bind inner(off);
        CHECK(profile::current() == nullptr);
      }
      CHECK(profile::current() == &prof);
      const profile::Scope t(Counter::math);
    }
    CHECK(prof.snapshot().calls(Counter::math) == 1);
  }

  TEST_CASE("profile: per-thread slots merge, and a full profile drops the extra thread") {
    constexpr int kCalls = 1000;
    for (int capacity : {8, 2}) {
      CAPTURE(capacity);
      profile::Profile prof(true, capacity);
      std::vector<std::thread> threads;
      for (int t = 0; t < 3; ++t)
        threads.emplace_back([&] {
          const profile::Bind bound(prof);
          for (int i = 0; i < kCalls; ++i) {
            const profile::Scope s(Counter::gemm_forward);
          }
          profile::timed(Counter::adam, [] {});
        });
      for (auto& t : threads) t.join();
      const profile::Snapshot s = prof.snapshot();
      const int recorded = capacity >= 3 ? 3 : capacity;
      CHECK(s.threads_recorded == recorded);
      CHECK(s.threads_dropped == 3 - recorded);
      CHECK(s.calls(Counter::gemm_forward) == static_cast<std::uint64_t>(recorded * kCalls));
      CHECK(s.calls(Counter::adam) == static_cast<std::uint64_t>(recorded));
      check_only(s, {Counter::gemm_forward, Counter::adam});
    }
  }

  TEST_CASE("profile: parallel_for counts one region and one barrier wait per parallel region") {
    for (int threads : {1, 2, 3}) {
      CAPTURE(threads);
      ThreadPool pool(threads);
      profile::Profile prof(true, threads + 1);
      {
        const profile::Bind bound(prof);
        for (int r = 0; r < 10; ++r)  // 10 chunks each, every chunk timed as one math call
          pool.parallel_for(
              100, 10, [](std::size_t, std::size_t) { const profile::Scope s(Counter::math); });
        for (int r = 0; r < 5; ++r)  // one chunk: runs inline, no region, no barrier
          pool.parallel_for(
              5, 10, [](std::size_t, std::size_t) { const profile::Scope s(Counter::math); });
        pool.parallel_for(0, 10, [](std::size_t, std::size_t) {});  // nothing at all
      }
      const profile::Snapshot s = prof.snapshot();
      const std::uint64_t regions = threads > 1 ? 10 : 0;
      CHECK(s.calls(Counter::pool_parallel_for) == regions);
      CHECK(s.calls(Counter::pool_barrier_wait) == regions);
      // whichever thread ran a chunk, it was counted in the caller's profile
      CHECK(s.calls(Counter::math) == 105);
      CHECK(s.threads_recorded >= 1);
      CHECK(s.threads_recorded <= threads);
      CHECK(s.threads_dropped == 0);
      check_only(s, {Counter::pool_parallel_for, Counter::pool_barrier_wait, Counter::math});
    }
  }

  TEST_CASE("profile: the pools of two concurrent runs record into their own profiles") {
    // a sweep's runs: each its own thread, pool and profile; the workers follow their caller
    profile::Profile a(true, 3), b(true, 3);
    auto run = [](profile::Profile& p, int regions) {
      ThreadPool pool(2);
      const profile::Bind bound(p);
      for (int r = 0; r < regions; ++r)
        pool.parallel_for(64, 8,
                          [](std::size_t, std::size_t) { profile::timed(Counter::loss, [] {}); });
    };
    std::thread ta(run, std::ref(a), 20), tb(run, std::ref(b), 30);
    ta.join();
    tb.join();
    const profile::Snapshot sa = a.snapshot(), sb = b.snapshot();
    CHECK(sa.calls(Counter::loss) == 20 * 8);
    CHECK(sb.calls(Counter::loss) == 30 * 8);
    CHECK(sa.calls(Counter::pool_barrier_wait) == 20);
    CHECK(sb.calls(Counter::pool_barrier_wait) == 30);
  }

  TEST_CASE("profile: the nets' kernels count every call through MlpCore") {
    // three layers of at most 64 inputs and outputs: one weight-gradient tile per layer
    using Net = csro::nn::Mlp<csro::nn::Act::identity, 5, 16, 8, 3>;
    constexpr int kRows = 130;  // kRowChunk = 64: chunks of 64, 64 and 2 rows
    constexpr int kChunks = 3, kLayers = 3;
    static_assert(csro::nn::kRowChunk == 64);
    csro::Arena arena("profile-net", Net::kArenaBytes + Net::Tape<kRows>::arena_bytes());
    Net net(arena, "net");
    Net::Tape<kRows> tape(arena, "net.tape");
    csro::Rng rng(1, "profile-test", 0);
    net.init(rng);
    std::vector<float> x(static_cast<std::size_t>(kRows) * 5, 0.25f), dy(kRows * 3, 1.0f);
    for (int threads : {1, 2}) {
      CAPTURE(threads);
      ThreadPool pool(threads);
      profile::Profile prof(true, threads + 1);
      const csro::test::AllocationCount heap;
      {
        const profile::Bind bound(prof);
        net.forward(pool, x.data(), kRows, tape);
        net.zero_grad();
        net.backward(pool, tape, dy.data(), nullptr);  // no input gradient
        net.adam_step(pool);                           // one chunk: the net is < kParamGrain
      }
      CHECK(heap.delta() == 0);
      const profile::Snapshot s = prof.snapshot();
      // forward: every chunk runs every layer
      CHECK(s.calls(Counter::gemm_forward) == kChunks * kLayers);
      // backward data, per chunk top-down: act' of every layer, dX for every layer but the first
      CHECK(s.calls(Counter::gemm_backward_data) == kChunks * (kLayers - 1));
      // backward weights: one tile per layer, each a gemm and (first tile row) the bias colsum
      CHECK(s.calls(Counter::gemm_backward_weights) == kLayers);
      CHECK(s.calls(Counter::act_bias_backward) == kChunks * kLayers + kLayers);
      CHECK(s.calls(Counter::adam) == 1);
      // parallel regions: forward rows, backward rows, weight tiles (Adam's one chunk is inline)
      const std::uint64_t regions = threads > 1 ? 3 : 0;
      CHECK(s.calls(Counter::pool_parallel_for) == regions);
      CHECK(s.calls(Counter::pool_barrier_wait) == regions);
      check_only(s, {Counter::gemm_forward, Counter::gemm_backward_data,
                     Counter::gemm_backward_weights, Counter::act_bias_backward, Counter::adam,
                     Counter::pool_parallel_for, Counter::pool_barrier_wait});
    }
  }

  TEST_CASE("profile: CSRO_PROFILE turns the counters off, and a bad value names itself") {
    {
      const EnvVar v("CSRO_PROFILE", nullptr);
      CHECK(profile::enabled_by_env());
    }
    for (const char* on : {"", "1"}) {
      const EnvVar v("CSRO_PROFILE", on);
      CHECK(profile::enabled_by_env());
    }
    {
      const EnvVar v("CSRO_PROFILE", "0");
      CHECK_FALSE(profile::enabled_by_env());
    }
    const EnvVar v("CSRO_PROFILE", "off");
    try {
      (void)profile::enabled_by_env();
      FAIL("no error");
    } catch (const csro::Error& e) {
      CHECK(e.info().key == "CSRO_PROFILE");
      CHECK(e.info().found == "'off'");
      CHECK(e.exit_code() == 2);
    }
  }

  TEST_CASE("profile: profile.json has every counter, in order, with the learner's stage names") {
    profile::Profile prof;
    {
      const profile::Bind bound(prof);
      profile::timed(Counter::collect, [] {});
      profile::timed(profile::learner_stage(0), [] {});
      profile::timed(profile::learner_stage(1), [] {});
      for (int i = 0; i < 4; ++i) profile::timed(Counter::env_step, [] {});
    }
    const profile::Snapshot s = prof.snapshot();
    const nlohmann::json j =
        nlohmann::json::parse(profile::to_json(s, {2, "avx2", {"cvae", "train"}}));
    CHECK(j.at("version") == 1);
    CHECK(j.at("enabled") == true);
    CHECK(j.at("threads") == 2);
    CHECK(j.at("kernel_variant") == "avx2");
    CHECK(j.at("timer") == "rdtsc");
    CHECK(j.at("wall_seconds").get<double>() > 0);
    const auto& counters = j.at("counters");
    // every fixed counter plus the two named learner stages (the other two left out)
    REQUIRE(counters.size() == static_cast<std::size_t>(profile::kCounters - 2));
    std::vector<std::string> names;
    for (const auto& c : counters) names.push_back(c.at("name"));
    CHECK(names[0] == "stage.collect");
    CHECK(names[1] == "stage.load");
    CHECK(names[2] == "stage.cvae");
    CHECK(names[3] == "stage.learner.train");  // "stage.train" is taken
    CHECK(names[4] == "stage.train");
    for (const auto& c : counters) {
      CAPTURE(c.dump());
      const double seconds = c.at("seconds"), share = c.at("share"), mean = c.at("mean_us");
      const std::uint64_t calls = c.at("calls");
      CHECK(seconds >= 0);
      CHECK(share == doctest::Approx(seconds / s.wall_seconds));
      CHECK(mean == doctest::Approx(calls > 0 ? seconds * 1e6 / static_cast<double>(calls) : 0));
      if (c.at("name") == "env.step") CHECK(calls == 4);
      if (c.at("name") == "stage.cvae") CHECK(calls == 1);
    }
    // disabled: said so, no counters
    profile::Profile off(false);
    const nlohmann::json k =
        nlohmann::json::parse(profile::to_json(off.snapshot(), {1, "ref", {}}));
    CHECK(k.at("enabled") == false);
    CHECK(k.at("counters").empty());
  }

  TEST_CASE("profile: a bound hot path allocates nothing") {
    ThreadPool pool(2);
    profile::Profile prof(true, 3);
    const profile::Bind bound(prof);
    pool.parallel_for(64, 8, [](std::size_t, std::size_t) {});  // workers claim their slots
    const csro::test::AllocationCount heap;
    for (int r = 0; r < 50; ++r) {
      const profile::Scope t(Counter::train);
      pool.parallel_for(64, 8,
                        [](std::size_t, std::size_t) { profile::timed(Counter::math, [] {}); });
    }
    CHECK(heap.delta() == 0);
  }
}

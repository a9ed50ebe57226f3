#include <atomic>
#include <cstring>
#include <thread>
#include <vector>

#include <doctest/doctest.h>

#include "engine/core/rng.hpp"
#include "engine/core/thread_pool.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

// Sum of n floats as per-chunk partials combined in chunk order: the partition depends on n and
// the grain only, so the bits must not depend on the thread count.
float chunked_sum(csro::ThreadPool& pool, const std::vector<float>& x, std::size_t grain,
                  std::vector<float>& partials) {
  const std::size_t chunks = csro::ThreadPool::chunk_count(x.size(), grain);
  partials.assign(chunks, 0.0f);
  pool.parallel_for(x.size(), grain, [&](std::size_t b, std::size_t e) {
    float s = 0.0f;
    for (std::size_t i = b; i < e; ++i) s += x[i];
    partials[b / grain] = s;
  });
  float total = 0.0f;
  for (float p : partials) total += p;
  return total;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("thread pool: a chunked reduction gives identical bits for 1 - 2 and 3 threads") {
    std::vector<float> x(1000003);
    csro::Rng rng(5, "pool-test", 0);
    for (auto& v : x) v = rng.normal() * 1e3f;  // wide magnitudes: order matters for the bits
    std::vector<float> partials;
    std::uint32_t bits[3];
    for (int threads = 1; threads <= 3; ++threads) {
      csro::ThreadPool pool(threads);
      CHECK(pool.threads() == threads);
      float result = 0;
      for (int rep = 0; rep < 20; ++rep) {  // repeats shake out scheduling differences
        const float r = chunked_sum(pool, x, 4096, partials);
        if (rep > 0) REQUIRE(std::memcmp(&r, &result, sizeof r) == 0);
        result = r;
      }
      std::memcpy(&bits[threads - 1], &result, sizeof result);
    }
    CHECK(bits[0] == bits[1]);
    CHECK(bits[0] == bits[2]);
  }

  TEST_CASE("thread pool: every item is visited exactly once - including ragged last chunks") {
    csro::ThreadPool pool(3);
    for (std::size_t n : {0u, 1u, 7u, 64u, 65u, 1000u}) {
      std::vector<std::atomic<int>> hits(n);
      pool.parallel_for(n, 8, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) hits[i].fetch_add(1);
      });
      for (auto& h : hits) CHECK(h.load() == 1);
    }
  }

  TEST_CASE("thread pool: parallel_for allocates nothing") {
    csro::ThreadPool pool(2);
    std::vector<float> out(4096);
    pool.parallel_for(out.size(), 256, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) out[i] = 1.0f;
    });
    csro::test::AllocationCount count;
    for (int rep = 0; rep < 1000; ++rep) {
      pool.parallel_for(out.size(), 256, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) out[i] += 1.0f;
      });
    }
    CHECK(count.delta() == 0);
    CHECK(out[4095] == 1001.0f);
  }

  TEST_CASE(
      "thread pool: fork runs each task once, whole on one thread when there are no more "
      "threads than tasks, with the bits of any thread count and no allocation") {
    std::vector<float> x(200003), y(100019);
    csro::Rng rng(7, "pool-fork-test", 0);
    for (auto& v : x) v = rng.normal() * 1e3f;
    for (auto& v : y) v = rng.normal() * 1e3f;
    std::vector<float> px, py;
    float sums[3][2];
    for (int threads = 1; threads <= 3; ++threads) {
      CAPTURE(threads);
      csro::ThreadPool pool(threads);
      int inner_threads[2] = {0, 0};
      bool one_thread[2] = {true, true};
      auto task = [&](int i, const std::vector<float>& v, std::vector<float>& partials) {
        return [&, i](csro::ThreadPool& inner) {
          inner_threads[i] = inner.threads();
          const std::thread::id me = std::this_thread::get_id();
          inner.parallel_for(v.size(), 4096, [&](std::size_t, std::size_t) {
            if (std::this_thread::get_id() != me) one_thread[i] = false;
          });
          sums[threads - 1][i] = chunked_sum(inner, v, 1000, partials);
        };
      };
      pool.fork(task(0, x, px), task(1, y, py));
      // 1 or 2 threads: each task whole on one thread; 3 threads: each over the whole pool
      const int expected_inner = threads == 3 ? 3 : 1;
      for (int i = 0; i < 2; ++i) {
        CHECK(inner_threads[i] == expected_inner);
        if (threads <= 2) CHECK(one_thread[i]);
      }
    }
    for (int t = 1; t < 3; ++t)
      for (int i = 0; i < 2; ++i) CHECK(std::memcmp(&sums[t][i], &sums[0][i], sizeof(float)) == 0);

    csro::ThreadPool pool(2);
    std::vector<float> a(4096), b(4096);
    auto fill = [](std::vector<float>& v) {
      return [&v](csro::ThreadPool& inner) {
        inner.parallel_for(v.size(), 256, [&](std::size_t lo, std::size_t hi) {
          for (std::size_t i = lo; i < hi; ++i) v[i] += 1.0f;
        });
      };
    };
    pool.fork(fill(a), fill(b));
    csro::test::AllocationCount count;
    for (int rep = 0; rep < 1000; ++rep) pool.fork(fill(a), fill(b));
    CHECK(count.delta() == 0);
    CHECK(a[4095] == 1001.0f);
    CHECK(b[0] == 1001.0f);
  }
}

#include <atomic>
#include <cstring>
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
}

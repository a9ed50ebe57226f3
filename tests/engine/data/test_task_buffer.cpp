// data/task_buffer: sampling batches from one task's transitions, and validation of in-memory data.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <set>
#include <vector>

#include <doctest/doctest.h>

#include "engine/core/error.hpp"
#include "engine/core/rng.hpp"
#include "engine/data/task_buffer.hpp"
#include "tests/engine/data/dataset_fixture.hpp"
#include "tests/support/alloc_counter.hpp"
#include "tests/support/error_text.hpp"

using csro::DatasetBuilder;
using csro::TaskBuffer;
using csro::test::catch_error;
using csro::test::kA;
using csro::test::kS;
using csro::test::point_builder;
using csro::test::value;

TEST_SUITE("unit") {
  TEST_CASE("task buffer: sampling is reproducible - uniform over rows - and allocation-free") {
    const DatasetBuilder b = point_builder();
    const TaskBuffer buf(b.info(), b.arrays());
    constexpr std::size_t kB = 256;
    std::vector<float> obs(kB * kS), act(kB * kA), rew(kB), next(kB * kS), term(kB);
    std::vector<std::uint32_t> rows(kB);
    const csro::BatchOut out{obs.data(),  act.data(),  rew.data(),
                             next.data(), term.data(), rows.data()};

    csro::Rng rng(5, "sample", 3);
    const csro::Rng::State saved = rng.state();
    csro::test::AllocationCount count;
    buf.sample(rng, kB, out);
    CHECK(count.delta() == 0);

    // every sampled row is the stored row
    std::set<std::uint32_t> seen;
    for (std::size_t k = 0; k < kB; ++k) {
      const std::size_t i = rows[k];
      REQUIRE(i < buf.size());
      seen.insert(rows[k]);
      REQUIRE(obs[k * kS + 1] == value(0, i, 1));
      REQUIRE(act[k * kA] == value(1, i, 0));
      REQUIRE(rew[k] == value(2, i, 0));
      REQUIRE(next[k * kS] == value(3, i, 0));
      REQUIRE(term[k] == static_cast<float>(b.arrays().terminals[i]));
    }
    CHECK(seen.size() == buf.size());  // 256 draws over 12 rows miss none (p < 1e-8)

    // the same Rng state gives the same rows; without the optional row output too
    const std::vector<std::uint32_t> first = rows;
    const std::vector<float> first_obs = obs;
    csro::Rng again(saved);
    csro::BatchOut no_rows = out;
    no_rows.rows = nullptr;
    std::fill(obs.begin(), obs.end(), -1.0f);
    buf.sample(again, kB, no_rows);
    CHECK(obs == first_obs);
    CHECK(again.state().block == rng.state().block);
    csro::Rng third(saved);
    buf.sample(third, kB, out);
    CHECK(rows == first);
    // a different stream gives different rows
    csro::Rng other(5, "sample", 4);
    buf.sample(other, kB, out);
    CHECK(rows != first);
  }

  TEST_CASE("task buffer: in-memory construction validates like the loader") {
    const DatasetBuilder b = point_builder();
    auto arrays = b.arrays();
    std::vector<float> rewards(arrays.rewards.begin(), arrays.rewards.end());
    rewards[2] = std::numeric_limits<float>::infinity();
    arrays.rewards = rewards;
    const auto e = catch_error([&] { TaskBuffer t(b.info(), arrays, "collector task 3"); });
    CAPTURE(e.text);
    CHECK(e.has("collector task 3"));
    CHECK(e.has("'rewards'"));
    CHECK(e.has("row 2"));
  }
}

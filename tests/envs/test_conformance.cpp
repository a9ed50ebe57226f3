// The conformance suite every environment passes, run over every registered type.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <tuple>

#include <doctest/doctest.h>

#include "engine/core/rng.hpp"
#include "envs/registry.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

float draw_uniform(void* state) {
  return static_cast<csro::Rng*>(state)->uniform();
}

// FNV-1a over the bytes of observations and rewards of `episodes` random-action episodes.
template <class E>
std::uint64_t rollout_hash(E& env, std::uint64_t seed, int episodes, bool* all_finite) {
  csro::Rng rng(seed, "conformance", 0);
  csro::envs::UniformSource noise{&rng, draw_uniform};
  std::uint64_t h = 0xcbf29ce484222325ull;
  auto mix = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ull;
  };
  *all_finite = true;
  for (int ep = 0; ep < episodes; ++ep) {
    env.set_task(ep % env.task_count());
    auto obs = env.reset(noise);
    mix(obs.data(), sizeof(float) * E::kObsDim);
    for (int t = 0; t < E::kMaxSteps; ++t) {
      typename E::Act a;
      for (int i = 0; i < E::kActDim; ++i)
        a[i] = rng.uniform(-1.2f, 1.2f);  // a bit outside the box
      const auto r = env.step(a);
      mix(r.obs.data(), sizeof(float) * E::kObsDim);
      mix(&r.reward, sizeof r.reward);
      *all_finite = *all_finite && r.obs.allFinite() && std::isfinite(r.reward);
      if (r.terminated || r.truncated) {
        if (r.truncated) CHECK(t + 1 == E::kMaxSteps);
        break;
      }
    }
  }
  return h;
}

template <class L>
struct AsTuple;
template <class... E>
struct AsTuple<csro::envs::TypeList<E...>> {
  using type = std::tuple<E...>;
};

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE_TEMPLATE_DEFINE("env conformance", E, env_conformance) {
    E env;
    bool finite = false;
    const auto h1 = rollout_hash(env, 11, 3, &finite);
    CHECK(finite);
    E again;
    const auto h2 = rollout_hash(again, 11, 3, &finite);
    CHECK(h1 == h2);  // same seed, same trajectory bits
    CHECK(E::kMaxSteps > 0);
    CHECK(env.task_count() > 0);

    // no heap allocation in set_task / reset / step after construction
    csro::Rng rng(1, "conformance-alloc", 0);
    csro::envs::UniformSource noise{&rng, draw_uniform};
    csro::test::AllocationCount count;
    for (int ep = 0; ep < 5; ++ep) {
      env.set_task(ep % env.task_count());
      env.reset(noise);
      for (int t = 0; t < E::kMaxSteps; ++t) {
        const auto r = env.step(E::Act::Constant(0.5f));
        if (r.terminated || r.truncated) break;
      }
    }
    CHECK(count.delta() == 0);
  }
  TEST_CASE_TEMPLATE_APPLY(env_conformance, AsTuple<csro::envs::EnvList>::type);
}

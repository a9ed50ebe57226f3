// Mlp hot paths: no heap after set-up, and the same bytes for every thread count and kernel
// variant; an optimizer checkpoint resumes to the same bytes.
#include <cstring>
#include <memory>
#include <vector>

#include <doctest/doctest.h>

#include "engine/nn/mlp.hpp"
#include "engine/nn/train_step.hpp"
#include "kernels/kernels.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

using csro::Arena;
using csro::Rng;
using csro::ThreadPool;
using csro::nn::Act;
namespace kernels = csro::kernels;

// Row count spans several row chunks with a ragged tail; widths span several dW tiles,
// with ragged ones.
using Net = csro::nn::Mlp<Act::tanh, 9, 70, 66, 5>;  // dW tiles of 64 and ragged ones
constexpr int kRows = 70;                            // row chunks of 64 and 6
using Step = csro::nn::MseTrainStep<Net, kRows>;

std::vector<float> uniform_vector(Rng& rng, std::size_t n) {
  std::vector<float> v(n);
  for (float& x : v) x = rng.uniform(-1.0f, 1.0f);
  return v;
}

// Parameters after `steps` MSE Adam steps with a fresh pool of `threads` threads.
std::vector<float> train(int threads, int steps) {
  Arena arena("det", Net::kArenaBytes + Step::kArenaBytes);
  ThreadPool pool(threads);
  Net net(arena, "net");
  Step step(arena, "net.step");
  Rng rng(21, "det", 0);
  net.init(rng, 0.3f);
  const auto x = uniform_vector(rng, kRows * Net::kIn), t = uniform_vector(rng, kRows * Net::kOut);
  for (int i = 0; i < steps; ++i) step.run(pool, net, x.data(), t.data(), kRows);
  const auto p = std::as_const(net).core().params();
  return {p.begin(), p.end()};
}

bool same_bytes(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Restores the kernel variant active at construction.
struct VariantGuard {
  kernels::Variant saved = kernels::active().variant;
  ~VariantGuard() { kernels::select(saved); }
};

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("mlp: no heap allocation across 100 train steps") {
    using Q = csro::nn::Mlp<Act::identity, 46, 256, 256, 256, 1>;
    using QStep = csro::nn::MseTrainStep<Q, 96>;
    {
      // the counter fires at all
      csro::test::AllocationCount count;
      auto p = std::make_unique<int>(1);
      REQUIRE(count.delta() >= 1);
    }
    Arena arena("heap", 2 * Q::kArenaBytes + QStep::kArenaBytes + Q::Tape<96>::arena_bytes());
    ThreadPool pool(2);
    Q q(arena, "q"), target(arena, "q_targ");
    QStep step(arena, "q.step");
    Q::Tape<96> extra(arena, "q.tape_pi");
    Rng rng(5, "heap", 0);  // 96 rows: two row chunks, so both threads work in every pass
    q.init(rng);
    target.copy_params_from(q);
    const auto x = uniform_vector(rng, 96 * 46), t = uniform_vector(rng, 96);
    std::vector<float> dx(96 * 46);
    // warm-up: first use of the kernel table, thread wake-ups
    step.run(pool, q, x.data(), t.data(), 96);

    csro::test::AllocationCount count;
    float loss = 0.0f;
    for (int i = 0; i < 100; ++i) {
      loss = step.run(pool, q, x.data(), t.data(), 96);
      q.forward(pool, x.data(), 96, extra);
      q.backward_input(pool, extra, t.data(), dx.data());
      target.polyak_update(pool, q, 0.005);
    }
    CHECK(count.delta() == 0);
    CHECK(std::isfinite(loss));
  }

  TEST_CASE("mlp: same bytes for 1 and 2 threads and every kernel variant") {
    VariantGuard guard;
    REQUIRE(kernels::select(kernels::Variant::ref));
    const auto reference = train(1, 50);
    CHECK(same_bytes(train(2, 50), reference));
    for (kernels::Variant v : {kernels::Variant::avx2, kernels::Variant::avx512}) {
      if (!kernels::available(v)) {
        MESSAGE("kernel variant " << kernels::name(v) << " not available here, skipped");
        continue;
      }
      CAPTURE(kernels::name(v));
      REQUIRE(kernels::select(v));
      CHECK(same_bytes(train(1, 50), reference));
      CHECK(same_bytes(train(2, 50), reference));
    }
    // the run moved the parameters
    CHECK_FALSE(same_bytes(train(1, 0), reference));
  }

  TEST_CASE("mlp: optimizer checkpoint resumes to the same bytes") {
    Arena arena("resume", 2 * Net::kArenaBytes + 2 * Step::kArenaBytes);
    ThreadPool pool(2);
    Net a(arena, "net"), b(arena, "net");
    Step sa(arena, "a.step"), sb(arena, "b.step");
    Rng rng(3, "resume", 0);
    a.init(rng, 0.3f);
    const auto x = uniform_vector(rng, kRows * Net::kIn),
               t = uniform_vector(rng, kRows * Net::kOut);
    for (int i = 0; i < 10; ++i) sa.run(pool, a, x.data(), t.data(), kRows);
    std::vector<std::byte> params, opt;
    a.save_params(params);
    a.save_optimizer(opt);
    CHECK(b.load_params(params, "params") == params.size());
    CHECK(b.load_optimizer(opt, "opt") == opt.size());
    CHECK(std::as_const(b).core().adam_steps() == 10);
    for (int i = 0; i < 10; ++i) {
      sa.run(pool, a, x.data(), t.data(), kRows);
      sb.run(pool, b, x.data(), t.data(), kRows);
    }
    const auto pa = std::as_const(a).core().params(), pb = std::as_const(b).core().params();
    CHECK(std::memcmp(pa.data(), pb.data(), pa.size_bytes()) == 0);
  }

  TEST_CASE("mlp: backward_step gives the bytes of backward then adam_step") {
    // two backwards per step, so the fused step also meets gradients accumulated before it
    for (int threads : {1, 2}) {
      CAPTURE(threads);
      Arena arena("fused", 2 * Net::kArenaBytes + 2 * Net::Tape<kRows>::arena_bytes());
      ThreadPool pool(threads);
      Net a(arena, "a"), b(arena, "b");
      Net::Tape<kRows> ta(arena, "a.tape"), tb(arena, "b.tape");
      Rng rng(9, "fused", 0);
      a.init(rng, 0.3f);
      b.copy_params_from(a);
      const auto p0 = std::as_const(a).core().params();
      const std::vector<float> initial(p0.begin(), p0.end());
      const auto x = uniform_vector(rng, kRows * Net::kIn),
                 dy = uniform_vector(rng, kRows * Net::kOut);
      for (int i = 0; i < 5; ++i) {
        a.zero_grad();
        a.forward(pool, x.data(), kRows, ta);
        a.backward(pool, ta, dy.data(), nullptr);
        a.backward(pool, ta, dy.data(), nullptr);
        a.adam_step(pool);
        b.zero_grad();
        b.forward(pool, x.data(), kRows, tb);
        b.backward(pool, tb, dy.data(), nullptr);
        b.backward_step(pool, tb, dy.data(), nullptr);
      }
      const auto& ca = std::as_const(a).core();
      const auto& cb = std::as_const(b).core();
      CHECK(cb.adam_steps() == 5);
      CHECK(std::memcmp(ca.params().data(), cb.params().data(), ca.params().size_bytes()) == 0);
      CHECK(std::memcmp(ca.adam_m().data(), cb.adam_m().data(), ca.adam_m().size_bytes()) == 0);
      CHECK(std::memcmp(ca.adam_v().data(), cb.adam_v().data(), ca.adam_v().size_bytes()) == 0);
      CHECK_FALSE(same_bytes({cb.params().begin(), cb.params().end()}, initial));  // they moved
    }
  }
}

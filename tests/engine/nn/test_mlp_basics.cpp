// Mlp basics: a hand-worked forward, the rlkit init, save/load, copy and polyak.
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "engine/core/error.hpp"
#include "engine/nn/mlp.hpp"

namespace {

using csro::Arena;
using csro::Rng;
using csro::ThreadPool;
using csro::nn::Act;

using QNet = csro::nn::Mlp<Act::identity, 46, 256, 256, 256, 1>;

bool same_bytes(std::span<const float> a, std::span<const float> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size_bytes()) == 0;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("mlp: forward with constant weights") {
    using Net = csro::nn::Mlp<Act::identity, 2, 3, 1>;
    Arena arena("const", Net::kArenaBytes + Net::Tape<2>::arena_bytes());
    ThreadPool pool(1);
    Net net(arena, "net");
    Net::Tape<2> tape(arena, "net.tape");
    auto l0 = net.layer<0>();
    auto l1 = net.layer<1>();
    // W0 = [[1, -1, 0.5], [2, 1, -0.5]], b0 = [0.5, 0, -1]; W1 = [1, 2, 3]^T, b1 = -0.25
    l0.weights() << 1.0f, -1.0f, 0.5f, 2.0f, 1.0f, -0.5f;
    l0.bias() << 0.5f, 0.0f, -1.0f;
    l1.weights() << 1.0f, 2.0f, 3.0f;
    l1.bias() << -0.25f;
    // row 0, x = [1, 2]:  z0 = [1+4+0.5, -1+2+0, 0.5-1-1] = [5.5, 1, -1.5] -> relu [5.5, 1, 0]
    //                     y = 5.5*1 + 1*2 + 0*3 - 0.25 = 7.25
    // row 1, x = [-1, 0]: z0 = [-1+0.5, 1+0, -0.5-1] = [-0.5, 1, -1.5] -> relu [0, 1, 0]
    //                     y = 0 + 2 + 0 - 0.25 = 1.75
    // (every intermediate is exact in float)
    const float x[4] = {1.0f, 2.0f, -1.0f, 0.0f};
    const float* y = net.forward(pool, x, 2, tape);
    CHECK(tape.rows() == 2);
    CHECK(y[0] == 7.25f);
    CHECK(y[1] == 1.75f);
    const float* h = tape.activation(0);
    CHECK(h[0] == 5.5f);
    CHECK(h[1] == 1.0f);
    CHECK(h[2] == 0.0f);
    CHECK(h[3] == 0.0f);
    CHECK(h[4] == 1.0f);
    CHECK(h[5] == 0.0f);
    CHECK(tape.out()(1, 0) == 1.75f);
  }

  TEST_CASE("mlp: arena budget matches the constexpr sizes") {
    Arena arena("budget", QNet::kArenaBytes + QNet::Tape<4096>::arena_bytes());
    QNet q(arena, "q");
    CHECK(arena.used() == QNet::kArenaBytes);
    QNet::Tape<4096> tape(arena, "q.tape");
    CHECK(arena.used() == arena.capacity());
    CHECK(QNet::kParamCount == 46 * 256 + 256 + 2 * (256 * 256 + 256) + 256 + 1);
    CHECK(QNet::Tape<16>::arena_bytes(csro::nn::TapeMode::inference) * 2 ==
          QNet::Tape<16>::arena_bytes(csro::nn::TapeMode::train));
  }

  TEST_CASE("mlp: rlkit init distribution") {
    Arena arena("init", 3 * QNet::kArenaBytes);
    QNet a(arena, "a"), b(arena, "b"), c(arena, "c");
    Rng ra(7, "init", 0), rb(7, "init", 0), rc(8, "init", 0);
    a.init(ra);
    b.init(rb);
    c.init(rc);
    CHECK(same_bytes(a.core().params(), b.core().params()));
    CHECK_FALSE(same_bytes(a.core().params(), c.core().params()));

    const auto& core = std::as_const(a).core();
    for (int l = 0; l < 3; ++l) {
      CAPTURE(l);
      const auto s = core.shape(l);
      const float bound = static_cast<float>(1.0 / std::sqrt(static_cast<double>(s.out)));
      const float* w = core.params().data() + core.w_offset(l);
      const std::size_t n = static_cast<std::size_t>(s.in) * s.out;
      double sum = 0.0, sq = 0.0;
      float max_abs = 0.0f;
      for (std::size_t i = 0; i < n; ++i) {
        REQUIRE(std::fabs(w[i]) <= bound);
        max_abs = std::max(max_abs, std::fabs(w[i]));
        sum += w[i];
        sq += static_cast<double>(w[i]) * w[i];
      }
      // U(-b, b): mean 0 (sd of the sample mean b/sqrt(3n) < 6e-4 here), variance b^2/3
      CHECK(std::fabs(sum / n) < 3e-3 * bound / 0.0625);
      CHECK(sq / n == doctest::Approx(bound * bound / 3.0).epsilon(0.05));
      CHECK(max_abs > 0.99f * bound);
      const float* bias = core.params().data() + core.b_offset(l);
      for (int j = 0; j < s.out; ++j) REQUIRE(bias[j] == 0.1f);
    }
    // output layer: W and b ~ U(-3e-3, 3e-3)
    const float* w3 = core.params().data() + core.w_offset(3);
    float max_abs = 0.0f;
    for (int i = 0; i < 256; ++i) {
      REQUIRE(std::fabs(w3[i]) <= 3e-3f);
      max_abs = std::max(max_abs, std::fabs(w3[i]));
    }
    CHECK(max_abs > 2.9e-3f);
    const float b3 = core.params()[core.b_offset(3)];
    CHECK(std::fabs(b3) <= 3e-3f);
    CHECK(b3 != 0.0f);
    // padding stays zero; gradients and moments start at zero
    for (std::size_t i = core.b_offset(3) + 1; i < core.block_floats(); ++i)  // b3 is 1 of 16
      REQUIRE(core.params()[i] == 0.0f);
    CHECK(core.block_floats() == core.b_offset(3) + 16);
    for (float g : core.grads()) REQUIRE(g == 0.0f);
    for (float m : core.adam_m()) REQUIRE(m == 0.0f);
    CHECK(core.adam_steps() == 0);
  }

  TEST_CASE("mlp: policy heads use the 1e-3 output bound") {
    using Policy = csro::nn::Mlp<Act::identity, 40, 256, 256, 256, 12>;
    Arena arena("policy", Policy::kArenaBytes);
    Policy pi(arena, "pi");
    Rng rng(1, "init", 0);
    pi.init(rng, csro::nn::kPolicyHeadInitBound);
    const auto head = std::as_const(pi).layer<3>();
    float max_abs = 0.0f;
    for (int i = 0; i < 256 * 12; ++i) max_abs = std::max(max_abs, std::fabs(head.w[i]));
    for (int j = 0; j < 12; ++j) max_abs = std::max(max_abs, std::fabs(head.b[j]));
    CHECK(max_abs <= 1e-3f);
    CHECK(max_abs > 0.99e-3f);
    CHECK(std::as_const(pi).layer<2>().b[0] == 0.1f);
  }

  TEST_CASE("mlp: save and load round trip") {
    Arena arena("io", 2 * QNet::kArenaBytes);
    QNet a(arena, "q"), b(arena, "q");
    Rng ra(1, "init", 0), rb(2, "init", 0);
    a.init(ra);
    b.init(rb);
    std::vector<std::byte> bytes;
    a.save_params(bytes);
    CHECK(bytes.size() == 8 + 4 + 4 + 4 * 8 + QNet::kParamCount * sizeof(float));
    CHECK(b.load_params(bytes, "mem") == bytes.size());
    CHECK(same_bytes(std::as_const(a).core().params(), std::as_const(b).core().params()));
    std::vector<std::byte> again;
    b.save_params(again);
    CHECK(again == bytes);
  }

  TEST_CASE("mlp: loading a mismatched shape names the layer and the shapes") {
    using Wider = csro::nn::Mlp<Act::identity, 47, 256, 256, 256, 1>;
    using Shallower = csro::nn::Mlp<Act::identity, 46, 256, 256, 1>;
    Arena arena("io", QNet::kArenaBytes + Wider::kArenaBytes + Shallower::kArenaBytes);
    QNet q(arena, "q");
    Wider w(arena, "q1");
    Shallower s(arena, "v");
    Rng rng(1, "init", 0);
    q.init(rng);
    w.init(rng);
    std::vector<std::byte> bytes;
    q.save_params(bytes);
    const auto before = std::vector<float>(std::as_const(w).core().params().begin(),
                                           std::as_const(w).core().params().end());
    try {
      w.load_params(bytes, "ckpt/agent.bin");
      FAIL("a mismatched shape loaded");
    } catch (const csro::Error& e) {
      CHECK(e.info().key == "q1.layer0");
      CHECK(e.info().expected == "47x256");
      CHECK(e.info().found == "46x256");
      CHECK(e.info().file == "ckpt/agent.bin");
      CHECK(std::string(e.what()).find("q1.layer0") != std::string::npos);
    }
    // nothing was changed by the failed load
    CHECK(std::memcmp(before.data(), std::as_const(w).core().params().data(),
                      before.size() * sizeof(float)) == 0);
    CHECK_THROWS_AS(s.load_params(bytes, "ckpt"), csro::Error);
    // a short buffer and a wrong section tag
    std::vector<std::byte> cut(bytes.begin(), bytes.end() - 4);
    CHECK_THROWS_AS(q.load_params(cut, "cut"), csro::Error);
    std::vector<std::byte> opt;
    q.save_optimizer(opt);
    CHECK_THROWS_AS(q.load_params(opt, "opt"), csro::Error);
  }

  TEST_CASE("mlp: copy and polyak update") {
    using Net = csro::nn::Mlp<Act::identity, 5, 33, 4>;
    Arena arena("polyak", 3 * Net::kArenaBytes + 2 * Net::Tape<8>::arena_bytes());
    ThreadPool pool(2);
    Net src(arena, "v"), tgt(arena, "v_targ"), ref(arena, "ref");
    Rng r1(1, "init", 0), r2(2, "init", 0);
    src.init(r1);
    tgt.init(r2);
    ref.copy_params_from(tgt);
    const auto& s = std::as_const(src).core();
    const auto& t = std::as_const(tgt).core();
    const auto& old = std::as_const(ref).core();
    CHECK(same_bytes(t.params(), old.params()));

    // target <- (1 - tau) target + tau source, float(1 - tau) and float(tau) as torch does
    const double tau = 0.005;
    tgt.polyak_update(pool, src, tau);
    const float keep = static_cast<float>(1.0 - tau), take = static_cast<float>(tau);
    std::size_t changed = 0;
    for (std::size_t i = 0; i < t.block_floats(); ++i) {
      const float want = old.params()[i] * keep + s.params()[i] * take;
      REQUIRE(t.params()[i] == want);
      changed += t.params()[i] != old.params()[i];
    }
    CHECK(changed > 100);
    // tau = 1 is a copy, tau = 0 changes nothing
    tgt.polyak_update(pool, src, 0.0);
    for (std::size_t i = 0; i < t.block_floats(); ++i)
      REQUIRE(t.params()[i] == old.params()[i] * keep + s.params()[i] * take);
    tgt.polyak_update(pool, src, 1.0);
    CHECK(same_bytes(t.params(), s.params()));

    // copy moves parameters only, and a backward after it sees the new weights: the cached
    // transposes are refreshed after copy and polyak
    Net::Tape<8> ta(arena, "a"), tb(arena, "b");
    std::vector<float> x(8 * 5), dy(8 * 4, 1.0f), dx_old(8 * 5), dx_new(8 * 5), dx_src(8 * 5);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = 0.1f * static_cast<float>(i % 7) - 0.3f;
    Rng r3(3, "init", 0);
    ref.init(r3);
    ref.forward(pool, x.data(), 8, ta);
    ref.backward_input(pool, ta, dy.data(), dx_old.data());
    src.forward(pool, x.data(), 8, tb);
    src.backward_input(pool, tb, dy.data(), dx_src.data());
    REQUIRE(dx_old != dx_src);
    ref.copy_params_from(src);
    CHECK(same_bytes(old.params(), s.params()));
    ref.forward(pool, x.data(), 8, ta);
    ref.backward_input(pool, ta, dy.data(), dx_new.data());
    CHECK(dx_new == dx_src);
    Rng r4(4, "init", 0);
    ref.init(r4);
    ref.forward(pool, x.data(), 8, ta);
    ref.backward_input(pool, ta, dy.data(), dx_old.data());
    ref.polyak_update(pool, src, 1.0);
    ref.forward(pool, x.data(), 8, ta);
    ref.backward_input(pool, ta, dy.data(), dx_new.data());
    CHECK(dx_new == dx_src);
    for (float g : old.grads()) REQUIRE(g == 0.0f);
  }
}

// Mlp gradients: finite differences of a double-precision re-implementation, gradient
// accumulation, backward_input, and an Mlp overfitting a tiny regression batch.
#include <algorithm>
#include <cmath>
#include <vector>

#include <doctest/doctest.h>

#include "engine/nn/mlp.hpp"
#include "engine/nn/train_step.hpp"
#include "tests/engine/nn/reference.hpp"

namespace {

using csro::Arena;
using csro::Rng;
using csro::ThreadPool;
using csro::nn::Act;

std::vector<float> uniform_vector(Rng& rng, std::size_t n, float lo, float hi) {
  std::vector<float> v(n);
  for (float& x : v) x = rng.uniform(lo, hi);
  return v;
}

// Max |a - b| over a tensor, against the tensor's largest |b|.
struct Diff {
  double max_err = 0.0, max_ref = 0.0;
  void add(double a, double b) {
    max_err = std::max(max_err, std::fabs(a - b));
    max_ref = std::max(max_ref, std::fabs(b));
  }
};

// Tolerance of the analytic float gradients against exact (double, central-difference)
// gradients, relative to the tensor's largest entry. Each float gradient element is a chain of
// at most ~100 fmas per layer over at most 4 layers, with float activations on the way, so its
// rounding error is a few hundred ulps of the tensor's scale (~2e-5); the central difference in
// double with h = 1e-6 is exact to ~1e-9 (truncation h^2 |f'''|, rounding 1e-16 |L| / h), and
// inputs and weights keep every pre-activation far from the ReLU kink at that h.
constexpr double kGradTol = 1e-4;
constexpr double kH = 1e-6;

// Checks dL/dx and dL/dparams of L = sum(R .* net(x)) for one net type.
template <class Net>
void check_gradients(int rows, float out_bound, std::uint64_t seed) {
  constexpr int kMax = 80;
  REQUIRE(rows <= kMax);
  Arena arena("fd", Net::kArenaBytes + Net::template Tape<kMax>::arena_bytes());
  ThreadPool pool(2);
  Net net(arena, "net");
  typename Net::template Tape<kMax> tape(arena, "net.tape");
  Rng rng(seed, "fd", 0);
  net.init(rng, out_bound);
  const auto& core = std::as_const(net).core();
  const std::vector<float> x =
      uniform_vector(rng, static_cast<std::size_t>(rows) * Net::kIn, -1.f, 1.f);
  const std::vector<float> r =
      uniform_vector(rng, static_cast<std::size_t>(rows) * Net::kOut, -1.f, 1.f);

  // analytic, float
  std::vector<float> dx(x.size());
  net.zero_grad();
  net.forward(pool, x.data(), rows, tape);
  net.backward(pool, tape, r.data(), dx.data());

  // forward agrees with the double re-implementation
  const std::vector<double> p = csro::test::params_as_double(core);
  std::vector<double> xd(x.begin(), x.end());
  const std::vector<double> y = csro::test::forward_double(core, p, xd, rows);
  Diff fwd;
  for (std::size_t i = 0; i < y.size(); ++i) fwd.add(tape.output()[i], y[i]);
  CHECK(fwd.max_err <= 1e-5 * std::max(1.0, fwd.max_ref));

  auto loss = [&](const std::vector<double>& pp, const std::vector<double>& xx) {
    return csro::test::weighted_sum(csro::test::forward_double(core, pp, xx, rows), r);
  };
  // input gradient
  Diff din;
  for (std::size_t i = 0; i < xd.size(); ++i) {
    const double keep = xd[i];
    xd[i] = keep + kH;
    const double lp = loss(p, xd);
    xd[i] = keep - kH;
    const double lm = loss(p, xd);
    xd[i] = keep;
    din.add(dx[i], (lp - lm) / (2 * kH));
  }
  CAPTURE(din.max_err);
  CAPTURE(din.max_ref);
  CHECK(din.max_ref > 0.0);
  CHECK(din.max_err <= kGradTol * din.max_ref);

  // weight and bias gradients, per layer
  std::vector<double> pp = p;
  for (int l = 0; l < core.layers(); ++l) {
    const auto s = core.shape(l);
    Diff dw, db;
    auto fd = [&](std::size_t at) {
      const double keep = pp[at];
      pp[at] = keep + kH;
      const double lp = loss(pp, xd);
      pp[at] = keep - kH;
      const double lm = loss(pp, xd);
      pp[at] = keep;
      return (lp - lm) / (2 * kH);
    };
    for (std::size_t i = 0; i < static_cast<std::size_t>(s.in) * s.out; ++i)
      dw.add(core.grads()[core.w_offset(l) + i], fd(core.w_offset(l) + i));
    for (int j = 0; j < s.out; ++j)
      db.add(core.grads()[core.b_offset(l) + j], fd(core.b_offset(l) + j));
    CAPTURE(l);
    CAPTURE(dw.max_err);
    CAPTURE(dw.max_ref);
    CAPTURE(db.max_err);
    CAPTURE(db.max_ref);
    CHECK(dw.max_ref > 0.0);
    CHECK(dw.max_err <= kGradTol * dw.max_ref);
    CHECK(db.max_err <= kGradTol * db.max_ref);
  }
}

}  // namespace

TEST_SUITE("unit") {
  // 70 rows span two row chunks; a width of 70 spans two dW column blocks. Output init 0.5 keeps
  // relu/tanh outputs away from their flat parts.
  TEST_CASE("mlp gradients: dense identity output vs finite differences") {
    check_gradients<csro::nn::DenseNet<6, 70, Act::identity>>(70, 0.5f, 1);
  }
  TEST_CASE("mlp gradients: dense relu output vs finite differences") {
    check_gradients<csro::nn::DenseNet<6, 5, Act::relu>>(70, 0.5f, 2);
  }
  TEST_CASE("mlp gradients: dense tanh output vs finite differences") {
    check_gradients<csro::nn::DenseNet<6, 5, Act::tanh>>(70, 0.5f, 3);
  }
  TEST_CASE("mlp gradients: 3-hidden-layer mlp vs finite differences") {
    check_gradients<csro::nn::Mlp<Act::tanh, 5, 70, 9, 6, 3>>(70, 0.5f, 4);
    check_gradients<csro::nn::Mlp<Act::identity, 7, 12, 12, 12, 2>>(33, 3e-3f, 5);
  }

  TEST_CASE("mlp gradients: backward accumulates and backward_input leaves gradients alone") {
    using Net = csro::nn::Mlp<Act::tanh, 4, 16, 16, 3>;
    Arena arena("acc", Net::kArenaBytes + 2 * Net::Tape<20>::arena_bytes());
    ThreadPool pool(2);
    Net net(arena, "enc");
    Net::Tape<20> t1(arena, "t1"), t2(arena, "t2");
    Rng rng(9, "acc", 0);
    net.init(rng, 0.5f);
    const auto x1 = uniform_vector(rng, 20 * 4, -1, 1), x2 = uniform_vector(rng, 20 * 4, -1, 1);
    const auto d1 = uniform_vector(rng, 20 * 3, -1, 1), d2 = uniform_vector(rng, 20 * 3, -1, 1);
    const auto& core = std::as_const(net).core();
    auto grads_of = [&](bool first, bool second) {
      net.zero_grad();
      net.forward(pool, x1.data(), 20, t1);  // two live forwards on two tapes
      net.forward(pool, x2.data(), 20, t2);
      if (first) net.backward(pool, t1, d1.data(), nullptr);
      if (second) net.backward(pool, t2, d2.data(), nullptr);
      return std::vector<float>(core.grads().begin(), core.grads().end());
    };
    const auto g1 = grads_of(true, false), g2 = grads_of(false, true), g12 = grads_of(true, true);
    double max_err = 0.0, max_ref = 0.0;
    for (std::size_t i = 0; i < g12.size(); ++i) {
      max_err = std::max(max_err, std::fabs(double(g12[i]) - (double(g1[i]) + g2[i])));
      max_ref = std::max(max_ref, std::fabs(double(g12[i])));
    }
    CHECK(max_ref > 0.0);
    CHECK(max_err <= 1e-6 * max_ref);

    // dx from backward_input equals backward's dx, and the gradients stay as they were
    std::vector<float> dxa(20 * 4), dxb(20 * 4);
    net.backward(pool, t1, d1.data(), dxa.data());
    const std::vector<float> before(core.grads().begin(), core.grads().end());
    net.backward_input(pool, t1, d1.data(), dxb.data());
    CHECK(dxa == dxb);
    CHECK(std::equal(before.begin(), before.end(), core.grads().begin()));
  }

  TEST_CASE("mlp: overfits a tiny regression batch") {
    using Net = csro::nn::Mlp<Act::identity, 3, 32, 32, 2>;
    using Step = csro::nn::MseTrainStep<Net, 16>;
    Arena arena("fit", Net::kArenaBytes + Step::kArenaBytes);
    ThreadPool pool(1);  // 1500 tiny steps: waking a worker would cost more than the work
    csro::nn::AdamConfig adam;
    adam.lr = 3e-3;
    Net net(arena, "net", adam);
    Step step(arena, "net.step");
    Rng rng(11, "fit", 0);
    net.init(rng);
    const auto x = uniform_vector(rng, 16 * 3, -1, 1), t = uniform_vector(rng, 16 * 2, -1, 1);
    const float first = step.run(pool, net, x.data(), t.data(), 16);
    float last = first;
    for (int i = 0; i < 1500; ++i) last = step.run(pool, net, x.data(), t.data(), 16);
    CAPTURE(first);
    CAPTURE(last);
    CHECK(first > 0.1f);
    CHECK(last < first * 1e-3f);
    CHECK(std::as_const(net).core().adam_steps() == 1501);
  }
}

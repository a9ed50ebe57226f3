// MlpCore::input_gradient_backward (the weight gradient of a loss of dc/dx, for BRAC's true
// gradient penalty) against central differences of F = sum_k v_k . dc/dx_k.
#include <algorithm>
#include <cmath>
#include <vector>

#include <doctest/doctest.h>

#include "engine/nn/mlp.hpp"

namespace {

using Net = csro::nn::Mlp<csro::nn::Act::identity, 5, 16, 12, 8, 1>;
constexpr int kRows = 6;

// F = sum_k v_k . (dc/dx)_k, with dc/dx from a forward and backward_input(dy = 1)
double input_gradient_dot(Net& net, csro::ThreadPool& pool, Net::Tape<kRows>& tape,
                          const std::vector<float>& x, const std::vector<float>& v) {
  std::vector<float> ones(kRows, 1.0f), gx(x.size());
  net.forward(pool, x.data(), kRows, tape);
  net.backward_input(pool, tape, ones.data(), gx.data());
  double f = 0.0;
  for (std::size_t i = 0; i < gx.size(); ++i) f += static_cast<double>(v[i]) * gx[i];
  return f;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("input gradient backward matches central differences of v . dc/dx") {
    csro::Arena arena("igb", Net::kArenaBytes + Net::Tape<kRows>::arena_bytes());
    csro::ThreadPool pool(1);
    Net net(arena, "c");
    Net::Tape<kRows> tape(arena, "c.tape");
    csro::Rng rng(17, "igb", 0);
    net.init(rng, 0.5f);  // a large output layer, so every layer's gradient is well above rounding
    std::vector<float> x(kRows * 5), v(kRows * 5);
    for (float& e : x) e = rng.uniform(-1.0f, 1.0f);
    for (float& e : v) e = rng.uniform(-1.0f, 1.0f);

    net.zero_grad();
    input_gradient_dot(net, pool, tape, x, v);  // leaves delta_l on the tape
    std::vector<float> rho_a(kRows * 16), rho_b(kRows * 16);
    net.core().input_gradient_backward(tape.core(), v.data(), rho_a.data(), rho_b.data());
    const std::vector<float> analytic(net.core().grads().begin(), net.core().grads().end());

    // F is linear in each single weight while no ReLU mask flips, so a central difference is
    // exact up to float rounding (~1e-6 relative here); h = 1e-3 flips no mask at these inputs
    const float h = 1e-3f;
    int checked = 0;
    double largest = 0.0;
    for (int l = 0; l < Net::kLayers; ++l) {
      const std::size_t w0 = net.core().w_offset(l), b0 = net.core().b_offset(l);
      for (std::size_t i = w0; i < w0 + 12; ++i, ++checked) {
        const float saved = net.core().params()[i];
        net.core().params()[i] = saved + h;
        const double fp = input_gradient_dot(net, pool, tape, x, v);
        net.core().params()[i] = saved - h;
        const double fm = input_gradient_dot(net, pool, tape, x, v);
        net.core().params()[i] = saved;
        CAPTURE(l);
        CAPTURE(i);
        const double numeric = (fp - fm) / (2.0 * h);
        CHECK(analytic[i] == doctest::Approx(numeric).epsilon(2e-3).scale(1e-3));
        largest = std::max(largest, std::abs(numeric));
      }
      CHECK(analytic[b0] == 0.0f);  // biases only move the masks
    }
    CHECK(checked == 4 * 12);
    CHECK(largest > 0.05);  // the check above compared real gradients, not zeros
  }
}

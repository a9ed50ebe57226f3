// CORRO's losses against fixtures worked out by hand (the arithmetic is in the comments) and
// against central finite differences of the loss on random inputs.
#include <cmath>
#include <functional>
#include <vector>

#include <doctest/doctest.h>

#include "engine/core/rng.hpp"
#include "engine/learners/corro/corro_losses.hpp"

namespace L = csro::losses;

namespace {

std::vector<float> random_values(int n, std::uint64_t stream, float scale = 1.0f) {
  csro::Rng rng(7, "test.corro", stream);
  std::vector<float> v(static_cast<std::size_t>(n));
  for (float& x : v) x = scale * rng.uniform(-1.0f, 1.0f);
  return v;
}

// d f / d x_i by central differences, against `grad`, for every i
void check_gradient(std::vector<float> x, const std::vector<float>& grad,
                    const std::function<double(const std::vector<float>&)>& f) {
  REQUIRE(x.size() == grad.size());
  const float h = 1e-3f;
  for (std::size_t i = 0; i < x.size(); ++i) {
    CAPTURE(i);
    const float keep = x[i];
    x[i] = keep + h;
    const double up = f(x);
    x[i] = keep - h;
    const double down = f(x);
    x[i] = keep;
    const double numeric = (up - down) / (2.0 * h);
    CHECK(grad[i] == doctest::Approx(numeric).epsilon(2e-2).scale(1e-2));
  }
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("corro loss fixture: CVAE KL to N(0, I), weighted by beta and averaged over rows") {
    // row 1: m = 1, log v = 0: -1/2 (1 + 0 - 1 - 1) = 0.5; row 2: m = 0, log v = ln 2:
    // -1/2 (1 + ln 2 - 0 - 2) = (1 - ln 2) / 2. beta = 0.2, 2 rows: 0.1 * (0.5 + 0.1534)
    const float enc[] = {1.0f, 0.0f, 0.0f, std::log(2.0f)};
    float grad[4];
    const float kl = L::cvae_kl(2, 1, enc, 0.2f, grad);
    CHECK(kl == doctest::Approx(0.1 * (0.5 + (1.0 - std::log(2.0)) / 2.0)).epsilon(1e-6));
    CHECK(grad[0] == doctest::Approx(0.1f));   // beta / rows * m
    CHECK(grad[1] == doctest::Approx(0.0f));   // beta / rows * -1/2 (1 - v), v = 1
    CHECK(grad[3] == doctest::Approx(0.05f));  // 0.1 * -1/2 * (1 - 2)
    float unweighted = 0;                      // the log's KL: the same mean without beta
    CHECK(L::cvae_kl(2, 1, enc, 0.2f, grad, &unweighted) == kl);
    CHECK(unweighted == doctest::Approx((0.5 + (1.0 - std::log(2.0)) / 2.0) / 2.0).epsilon(1e-6));

    const auto x = random_values(3 * 2 * 4, 1);
    std::vector<float> g(x.size());
    L::cvae_kl(3, 4, x.data(), 0.2f, g.data());
    check_gradient(x, g, [&](const std::vector<float>& in) {
      std::vector<float> scratch(in.size());
      return static_cast<double>(L::cvae_kl(3, 4, in.data(), 0.2f, scratch.data()));
    });
  }

  TEST_CASE("corro loss fixture: CVAE reconstruction is the two MSEs, each over its elements") {
    // s'^ = (1, 2), r^ = 0.5 against s' = (0, 0), r = 1: (1 + 4) / 2 + 0.25 = 2.75
    const float dec[] = {1.0f, 2.0f, 0.5f}, next[] = {0.0f, 0.0f}, rew[] = {1.0f};
    float grad[3];
    CHECK(L::cvae_reconstruction(1, 2, dec, next, rew, grad) == doctest::Approx(2.75f));
    CHECK(grad[0] == doctest::Approx(1.0f));   // 2 * 1 / 2
    CHECK(grad[1] == doctest::Approx(2.0f));   // 2 * 2 / 2
    CHECK(grad[2] == doctest::Approx(-1.0f));  // 2 * -0.5 / 1
    float mse[2];                              // the log's terms: (1 + 4) / 2 and 0.25
    CHECK(L::cvae_reconstruction(1, 2, dec, next, rew, grad, mse) == doctest::Approx(2.75f));
    CHECK(mse[0] == doctest::Approx(2.5f));
    CHECK(mse[1] == doctest::Approx(0.25f));

    const auto d = random_values(4 * 3, 2), s = random_values(4 * 2, 3), r = random_values(4, 4);
    std::vector<float> g(d.size());
    L::cvae_reconstruction(4, 2, d.data(), s.data(), r.data(), g.data());
    check_gradient(d, g, [&](const std::vector<float>& in) {
      std::vector<float> scratch(in.size());
      return static_cast<double>(
          L::cvae_reconstruction(4, 2, in.data(), s.data(), r.data(), scratch.data()));
    });
  }

  TEST_CASE("corro loss fixture: the CVAE's reparameterisation and its backward") {
    // m = 0.5, log v = ln 4 (sigma 2), eps = 0.25: u = 0.5 + 2 * 0.25 = 1
    const float enc[] = {0.5f, std::log(4.0f)}, eps[] = {0.25f};
    float u[1];
    L::cvae_reparameterise(1, 1, enc, eps, u);
    CHECK(u[0] == doctest::Approx(1.0f));
    // f = 3 u: df/dm = 3, df/dlog v = 3 * sigma / 2 * eps = 0.75
    const float gu[] = {3.0f};
    float g[2] = {0.0f, 0.0f};
    L::cvae_reparameterise_backward(1, 1, enc, eps, gu, g);
    CHECK(g[0] == doctest::Approx(3.0f));
    CHECK(g[1] == doctest::Approx(0.75f));

    const auto x = random_values(2 * 2 * 3, 5), e = random_values(2 * 3, 6),
               c = random_values(6, 7);
    std::vector<float> grad(x.size(), 0.0f);
    L::cvae_reparameterise_backward(2, 3, x.data(), e.data(), c.data(), grad.data());
    check_gradient(x, grad, [&](const std::vector<float>& in) {
      std::vector<float> out(6);
      L::cvae_reparameterise(2, 3, in.data(), e.data(), out.data());
      double s = 0;
      for (int i = 0; i < 6; ++i)
        s += static_cast<double>(c[static_cast<std::size_t>(i)]) * out[static_cast<std::size_t>(i)];
      return s;
    });
  }

  TEST_CASE("corro loss fixture: L2 normalisation and its backward (F.normalize)") {
    const float x[] = {3.0f, 4.0f, 0.0f, 0.0f};
    float y[4], norms[2];
    L::l2_normalize(2, 2, x, y, norms);
    CHECK(y[0] == doctest::Approx(0.6f));
    CHECK(y[1] == doctest::Approx(0.8f));
    CHECK(norms[0] == doctest::Approx(5.0f));
    CHECK(y[2] == 0.0f);  // a zero row stays zero (the norm is clamped at 1e-12)
    // f = y_0: d/dx = (e_0 - y y_0) / 5 = ((1 - 0.36) / 5, -0.48 / 5)
    const float gy[] = {1.0f, 0.0f, 1.0f, 1.0f};
    float gx[4];
    L::l2_normalize_backward(2, 2, y, norms, gy, gx);
    CHECK(gx[0] == doctest::Approx(0.128f));
    CHECK(gx[1] == doctest::Approx(-0.096f));
    CHECK(gx[2] == 0.0f);
    CHECK(gx[3] == 0.0f);

    const auto in = random_values(3 * 5, 8), c = random_values(3 * 5, 9);
    std::vector<float> out(in.size()), n(3), grad(in.size());
    L::l2_normalize(3, 5, in.data(), out.data(), n.data());
    L::l2_normalize_backward(3, 5, out.data(), n.data(), c.data(), grad.data());
    check_gradient(in, grad, [&](const std::vector<float>& v) {
      std::vector<float> o(v.size()), nn(3);
      L::l2_normalize(3, 5, v.data(), o.data(), nn.data());
      double s = 0;
      for (std::size_t i = 0; i < o.size(); ++i) s += static_cast<double>(c[i]) * o[i];
      return s;
    });
  }

  TEST_CASE("corro loss fixture: InfoNCE with the positive at index 0") {
    // q = k = (1, 0), one negative (0, 1), tau = 1: logits (1, 0),
    // L = -log(e / (e + 1)) = log(1 + e^-1); dL/dlogit_0 = sigma(1) - 1, dL/dlogit_1 = 1 - sigma(1)
    const float q[] = {1.0f, 0.0f}, k[] = {1.0f, 0.0f}, n[] = {0.0f, 1.0f};
    float gq[2], gk[2], gn[2];
    const float loss = L::info_nce(1, 1, 2, q, k, n, 1.0f, gq, gk, gn);
    CHECK(loss == doctest::Approx(std::log1p(std::exp(-1.0))).epsilon(1e-6));
    const double p0 = 1.0 / (1.0 + std::exp(-1.0));
    CHECK(gq[0] == doctest::Approx(p0 - 1.0));  // (p0 - 1) k
    CHECK(gq[1] == doctest::Approx(1.0 - p0));  // p1 n
    CHECK(gk[0] == doctest::Approx(p0 - 1.0));
    CHECK(gn[0] == doctest::Approx(1.0 - p0));  // p1 q
    CHECK(gn[1] == doctest::Approx(0.0));

    // b = 2 queries, 3 negatives each, L = 4, tau = 0.1 (CORRO's): every input's gradient
    const int b = 2, m = 3, l = 4;
    const auto qs = random_values(b * l, 10, 0.5f), ks = random_values(b * l, 11, 0.5f),
               ns = random_values(b * m * l, 12, 0.5f);
    std::vector<float> all(qs);
    all.insert(all.end(), ks.begin(), ks.end());
    all.insert(all.end(), ns.begin(), ns.end());
    auto nce = [&](const std::vector<float>& v, float* g) {
      std::vector<float> scratch(v.size());
      float* out = g ? g : scratch.data();
      return static_cast<double>(L::info_nce(b, m, l, v.data(), v.data() + b * l,
                                             v.data() + 2 * b * l, 0.1f, out, out + b * l,
                                             out + 2 * b * l));
    };
    std::vector<float> grad(all.size());
    nce(all, grad.data());
    check_gradient(all, grad, [&](const std::vector<float>& v) { return nce(v, nullptr); });
  }

  TEST_CASE("corro loss fixture: self-attention aggregation and its backward to w and bias") {
    // e = (1, 3), w = 0.5, bias = 0.1: scores (0.6, 1.6), a = softmax = (1, e) / (1 + e),
    // z = a_1 + 3 a_2
    const float e[] = {1.0f, 3.0f}, w[] = {0.5f};
    float a[2], z[1];
    L::attention_aggregate(1, 2, 1, e, w, 0.1f, a, z);
    const double a2 = std::exp(1.0) / (1.0 + std::exp(1.0));
    CHECK(a[1] == doctest::Approx(a2));
    CHECK(z[0] == doctest::Approx((1.0 - a2) + 3.0 * a2));
    // equal scores give the mean
    const float w0[] = {0.0f};
    L::attention_aggregate(1, 2, 1, e, w0, 0.0f, a, z);
    CHECK(z[0] == doctest::Approx(2.0f));

    // 2 tasks of 3 rows, L = 4: d(c . z)/dw and d/dbias against finite differences
    const int tasks = 2, n = 3, l = 4;
    const auto es = random_values(tasks * n * l, 13), c = random_values(tasks * l, 14);
    auto wb = random_values(l + 1, 15);  // w, then bias
    std::vector<float> weights(tasks * n), zs(tasks * l), grad(l + 1);
    L::attention_aggregate(tasks, n, l, es.data(), wb.data(), wb[l], weights.data(), zs.data());
    grad[l] = L::attention_aggregate_backward(tasks, n, l, es.data(), weights.data(), c.data(),
                                              grad.data());
    check_gradient(wb, grad, [&](const std::vector<float>& v) {
      std::vector<float> aw(tasks * n), zz(tasks * l);
      L::attention_aggregate(tasks, n, l, es.data(), v.data(), v[l], aw.data(), zz.data());
      double s = 0;
      for (std::size_t i = 0; i < zz.size(); ++i) s += static_cast<double>(c[i]) * zz[i];
      return s;
    });
  }
}

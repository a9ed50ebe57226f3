// Each CSRO loss against a fixture worked out by hand (the arithmetic is in the comments).
#include <cmath>
#include <cstdint>

#include <doctest/doctest.h>

#include "engine/csro/losses.hpp"

namespace L = csro::losses;

TEST_SUITE("unit") {
  TEST_CASE("loss fixture: Q target y = scale r + (1 - d) gamma V_targ(s' z)") {
    const float r[] = {1.0f, -2.0f}, d[] = {0.0f, 1.0f}, vt[] = {10.0f, 10.0f};
    float y[2];
    L::q_target(2, r, d, vt, 100.0f, 0.9f, y);
    CHECK(y[0] == doctest::Approx(109.0f));   // 100 * 1 + 0.9 * 10
    CHECK(y[1] == doctest::Approx(-200.0f));  // terminal: no bootstrap
  }

  TEST_CASE("loss fixture: twin Q is the sum of two mean squared errors") {
    const float q1[] = {1, 2}, q2[] = {0, 4}, y[] = {1, 1};
    float g1[2], g2[2];
    // mean(0^2, 1^2) + mean((-1)^2, 3^2) = 0.5 + 5
    CHECK(L::twin_q(2, q1, q2, y, g1, g2) == doctest::Approx(5.5f));
    CHECK(g1[0] == 0.0f);
    CHECK(g1[1] == doctest::Approx(1.0f));  // 2 * d / rows
    CHECK(g2[0] == doctest::Approx(-1.0f));
    CHECK(g2[1] == doctest::Approx(3.0f));
  }

  TEST_CASE("loss fixture: V regresses on min Q minus log pi") {
    const float v[] = {1, 0}, q1[] = {2, 5}, q2[] = {3, 1}, lp[] = {0.5f, -1.0f};
    float g[2];
    // v_hat = (2 - 0.5, 1 + 1) = (1.5, 2); d = (-0.5, -2); mean d^2 = 2.125
    CHECK(L::value(2, v, q1, q2, lp, true, g) == doctest::Approx(2.125f));
    CHECK(g[0] == doctest::Approx(-0.5f));
    CHECK(g[1] == doctest::Approx(-2.0f));
    // without the entropy term v_hat = (2, 1): d = (-1, -1)
    CHECK(L::value(2, v, q1, q2, lp, false, g) == doctest::Approx(1.0f));
  }

  TEST_CASE("loss fixture: policy loss log pi - min Q plus the mean and log-std regularisers") {
    const float lp[] = {0.5f, -1.0f}, q1[] = {2, 5}, q2[] = {3, 1};
    const float mean[] = {1, -2}, log_std[] = {0, -1};
    float glp[2], gq1[2], gq2[2], gm[2] = {0, 0}, gs[2] = {0, 0};
    // mean(0.5 - 2, -1 - 1) = -1.75; reg = 1e-3 * (1 + 4) / 2 + 1e-3 * (0 + 1) / 2 = 3e-3
    const float loss =
        L::policy(2, 1, lp, q1, q2, mean, log_std, 1e-3f, 1e-3f, glp, gq1, gq2, gm, gs);
    CHECK(loss == doctest::Approx(-1.747f));
    CHECK(glp[0] == doctest::Approx(0.5f));
    CHECK(gq1[0] == doctest::Approx(-0.5f));  // row 0: Q1 is the min
    CHECK(gq2[0] == 0.0f);
    CHECK(gq1[1] == 0.0f);  // row 1: Q2 is the min
    CHECK(gq2[1] == doctest::Approx(-0.5f));
    CHECK(gm[0] == doctest::Approx(1e-3f));  // 2 * 1e-3 * mu / count
    CHECK(gm[1] == doctest::Approx(-2e-3f));
    CHECK(gs[1] == doctest::Approx(-1e-3f));
  }

  TEST_CASE("loss fixture: FOCAL distance metric on two different tasks") {
    const float z[] = {0.0f, 1.0f};
    const std::int32_t ids[] = {3, 7};
    float g[2];
    // m = 1, NEG = 1 / 1.1, loss = 10 * NEG / (1 + 1e-3)
    const float loss = L::focal_distance_metric(2, 1, z, ids, 10.0f, g);
    CHECK(loss == doctest::Approx(10.0 / 1.1 / 1.001).epsilon(1e-5));
    // d/dz0 = 10 / 1.001 * (-1 / 1.1^2) * 2 (z0 - z1) = +16.512...
    CHECK(g[0] == doctest::Approx(10.0 / 1.001 * 2.0 / (1.1 * 1.1)).epsilon(1e-5));
    CHECK(g[1] == doctest::Approx(-g[0]));
  }

  TEST_CASE("loss fixture: CLUB upper bound with negatives inside one task") {
    // e = (0, 1), mu = (0, 0.5), var = (1, 0.5)
    // pos = mean_j (e_j - mu_j)^2 / var_j = (0 + 0.25 / 0.5) / 2 = 0.25
    // neg = mean_ij (e_j - mu_i)^2 / var_i = (0 + 1 + 0.5 + 0.5) / 4 = 0.5
    const float e[] = {0.0f, 1.0f}, mu[] = {0.0f, 0.5f}, var[] = {1.0f, 0.5f};
    float g[2];
    const float loss = L::club_upper_bound(1, 2, 1, e, mu, var, 25.0f, g);
    CHECK(loss == doctest::Approx(25.0f * 0.25f));
    // d/de_0 = 25 * (0 + (1/4) (0 + 2 (0 - 0.5) / 0.5)) = -12.5;  d/de_1 = 25 * (-1 + 1) = 0
    CHECK(g[0] == doctest::Approx(-12.5f));
    CHECK(g[1] == doctest::Approx(0.0f).epsilon(1e-6));
  }

  TEST_CASE("loss fixture: variational fit is the Gaussian NLL through the tanh-softplus head") {
    // e = 0.5, head = (0.2, 0): mu = 0.2, var = softplus(0) = ln 2
    // nll = 0.09 / (2 ln 2) + ln(ln 2) / 2 = -0.1183351
    const float e[] = {0.5f}, head[] = {0.2f, 0.0f};
    float mu[1], var[1], scratch[2], g[2];
    const float loss = L::variational_fit(1, 1, e, head, 10.0f, mu, var, scratch, g);
    CHECK(mu[0] == doctest::Approx(0.2f));
    CHECK(var[0] == doctest::Approx(std::log(2.0f)));
    CHECK(loss == doctest::Approx(-1.183351f).epsilon(1e-5));
    // d/dmu = -10 (e - mu) / var = -4.32809;  d/dhead_var = 10 (-(e-mu)^2 / (2 var^2) + 1/(2 var))
    // sigmoid(0)
    CHECK(g[0] == doctest::Approx(-4.32809f).epsilon(1e-5));
    CHECK(g[1] == doctest::Approx(3.13843f).epsilon(1e-5));
  }

  // ---- Offline PEARL pieces (baselines.md 2.2) ----
  // One task, two rows, L = 1: (mu, var) = (0.2, 1) and (0.6, 0.5), the variances entered through
  // softplus^-1(v) = log(e^v - 1). Precision 1 + 2 = 3: var_t = 1/3, mu_t = (0.2 + 0.6 * 2) / 3.
  const float kPearlOut[] = {0.2f, 0.54132485f, 0.6f, -0.43275213f};

  TEST_CASE("loss fixture: PEARL product of Gaussians") {
    float var_rows[2], mu_t, var_t;
    L::pog_posterior(1, 2, 1, kPearlOut, var_rows, &mu_t, &var_t);
    CHECK(var_rows[0] == doctest::Approx(1.0f).epsilon(1e-5));
    CHECK(var_rows[1] == doctest::Approx(0.5f).epsilon(1e-5));
    CHECK(var_t == doctest::Approx(1.0f / 3.0f).epsilon(1e-5));
    CHECK(mu_t == doctest::Approx(1.4f / 3.0f).epsilon(1e-5));
  }

  TEST_CASE(
      "loss fixture: PEARL posterior backward against the hand formula and finite differences") {
    float var_rows[2], mu_t, var_t, grad[4];
    L::pog_posterior(1, 2, 1, kPearlOut, var_rows, &mu_t, &var_t);
    // f = 2 mu_t + 3 var_t
    const float gmu = 2.0f, gvar = 3.0f;
    L::pog_backward(1, 2, 1, kPearlOut, var_rows, &mu_t, &var_t, &gmu, &gvar, grad);
    CHECK(grad[0] == doctest::Approx(2.0f / 3.0f).epsilon(1e-5));  // 2 * var_t * p_1 = 2/3
    CHECK(grad[2] == doctest::Approx(4.0f / 3.0f).epsilon(1e-5));  // 2 * var_t * p_2 = 4/3
    auto f = [&](const float* out) {
      float vr[2], m, v;
      L::pog_posterior(1, 2, 1, out, vr, &m, &v);
      return 2.0 * m + 3.0 * v;
    };
    for (int i = 0; i < 4; ++i) {
      float plus[4], minus[4];
      for (int k = 0; k < 4; ++k) plus[k] = minus[k] = kPearlOut[k];
      const float h = 1e-2f;
      plus[i] += h;
      minus[i] -= h;
      const double numeric = (f(plus) - f(minus)) / (2.0 * h);
      CHECK(grad[i] == doctest::Approx(numeric).epsilon(2e-3));
    }
  }

  TEST_CASE("loss fixture: PEARL KL to the prior N(0 s_p^2)") {
    const float mu = 1.4f / 3.0f, var = 1.0f / 3.0f;
    float gmu, gvar;
    // 0.1 * [0.5 log(0.0025 / (1/3)) + (1/3 + mu^2) / 0.005 - 0.5] = 0.1 * 107.27579
    CHECK(L::kl_to_prior(1, 1, &mu, &var, 0.05f, 0.1f, &gmu, &gvar) ==
          doctest::Approx(10.727579f).epsilon(1e-5));
    CHECK(gmu == doctest::Approx(18.666667f).epsilon(1e-5));  // 0.1 * mu / 0.0025
    CHECK(gvar == doctest::Approx(19.85f).epsilon(1e-5));     // 0.1 * (-0.5 * 3 + 0.5 / 0.0025)
    // at the prior itself the KL and both gradients vanish
    const float zero = 0.0f, prior = 0.0025f;
    CHECK(L::kl_to_prior(1, 1, &zero, &prior, 0.05f, 0.1f, &gmu, &gvar) == doctest::Approx(0.0f));
    CHECK(gmu == 0.0f);
    CHECK(gvar == doctest::Approx(0.0f));
  }

  // ---- BRAC (spec 3.5); softplus(0) = ln 2, softplus(1) = 1.3132617, softplus(-1) = 0.3132617
  // ----
  TEST_CASE(
      "loss fixture: BRAC KL dual divergence and its gradient through the policy's critic value") {
    const float cd[] = {0.0f, 1.0f}, cp[] = {0.0f, -1.0f};
    float div[2], grad[2];
    // D_0 = -ln 2 + ln(ln 2) + 1 = -0.0596601; D_1 = -1.3132617 + ln(0.3132617) + 1 = -1.4739780
    CHECK(L::kl_dual_divergence(2, cd, cp, div, grad) ==
          doctest::Approx(-0.7668191f).epsilon(1e-5));
    CHECK(div[0] == doctest::Approx(-0.0596601f).epsilon(1e-5));
    CHECK(div[1] == doctest::Approx(-1.4739780f).epsilon(1e-5));
    CHECK(grad[0] == doctest::Approx(0.7213475f).epsilon(1e-5));  // sigmoid(0) / ln 2
    CHECK(grad[1] == doctest::Approx(0.8585200f).epsilon(1e-5));  // sigmoid(-1) / softplus(-1)
  }

  TEST_CASE("loss fixture: BRAC dual critic loss with the output-value penalty quirk") {
    const float cd[] = {0.0f, 1.0f}, cp[] = {0.0f, -1.0f}, ci[] = {0.5f, -2.0f};
    float gd[2], gp[2], gi[2];
    // -mean D = 0.7668191; slopes 0.5 and 2: penalty 5 * mean(0, 1) = 2.5
    CHECK(L::dual_critic(2, cd, cp, ci, 5.0f, gd, gp, gi) ==
          doctest::Approx(3.2668191f).epsilon(1e-5));
    CHECK(gd[0] == doctest::Approx(0.25f).epsilon(1e-5));  // sigmoid(c_data) / rows
    CHECK(gd[1] == doctest::Approx(0.3655293f).epsilon(1e-5));
    CHECK(gp[0] == doctest::Approx(-0.3606738f).epsilon(1e-5));  // -sigmoid(c) / softplus(c) / rows
    CHECK(gp[1] == doctest::Approx(-0.4292600f).epsilon(1e-5));
    CHECK(gi[0] == 0.0f);                                  // |c| <= 1: no penalty
    CHECK(gi[1] == doctest::Approx(-5.0f).epsilon(1e-5));  // 5 * 2 * (2 - 1) * (-2 / 2) / rows
  }

  TEST_CASE("loss fixture: true gradient penalty on the action columns of dc/dx") {
    // g = (3, 4): ||g|| = 5, excess 4: 5 * 4^2 = 80; v = 5 * 2 * 4 * g / 5 = (24, 32)
    const float gx[] = {9.0f, 3.0f, 4.0f, 9.0f};
    float v[4];
    CHECK(L::input_gradient_penalty(1, 4, 1, 2, gx, 5.0f, v) == doctest::Approx(80.0f));
    CHECK(v[0] == 0.0f);
    CHECK(v[1] == doctest::Approx(24.0f));
    CHECK(v[2] == doctest::Approx(32.0f));
    CHECK(v[3] == 0.0f);
    const float small[] = {0.0f, 0.3f, 0.4f, 0.0f};  // ||g|| = 0.5 <= 1: nothing
    CHECK(L::input_gradient_penalty(1, 4, 1, 2, small, 5.0f, v) == 0.0f);
    CHECK(v[1] == 0.0f);
  }
}

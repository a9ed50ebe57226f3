// Each actor-critic loss (SAC backbone, BRAC) against a fixture worked out by hand (the
// arithmetic is in the comments).
#include <cmath>
#include <cstdint>

#include <doctest/doctest.h>

#include "engine/rl/losses.hpp"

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

// The Gaussian-product posterior and its KL against fixtures worked out by hand and finite
// differences.
#include <cmath>
#include <cstdint>

#include <doctest/doctest.h>

#include "engine/learners/gaussian_posterior.hpp"

namespace L = csro::losses;

TEST_SUITE("unit") {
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
}

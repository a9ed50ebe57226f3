// Each of CSRO's mutual-information losses against a fixture worked out by hand (the arithmetic
// is in the comments).
#include <cmath>
#include <cstdint>

#include <doctest/doctest.h>

#include "engine/learners/csro/mi_losses.hpp"

namespace L = csro::losses;

TEST_SUITE("unit") {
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
}

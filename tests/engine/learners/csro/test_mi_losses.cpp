// Each of CSRO's mutual-information losses against a fixture worked out by hand (the arithmetic
// is in the comments); CLUB's two negative modes also against the explicit pair sums in double
// precision, their gradients against central differences of those sums.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <doctest/doctest.h>

#include "engine/core/rng.hpp"
#include "engine/learners/csro/mi_losses.hpp"

namespace L = csro::losses;

namespace {

using L::ClubNegatives;
using DVec = std::vector<double>;

// L_minMI by its definition: -mean_{r,d} (e_r - mu_r)^2 / var_r + the mean over the negative
// pairs (i, j) and d of (e_j - mu_i)^2 / var_i, with (i, j) inside one task (task) or over all
// rows (batch): O((T n)^2 L) terms, summed in double.
double club_brute(int tasks, int n, int dim, const DVec& e, const DVec& mu, const DVec& var,
                  double w, ClubNegatives mode) {
  const int rows = tasks * n;
  auto at = [dim](int r, int d) { return static_cast<std::size_t>(r) * dim + d; };
  double pos = 0;
  for (int r = 0; r < rows; ++r)
    for (int d = 0; d < dim; ++d)
      pos += (e[at(r, d)] - mu[at(r, d)]) * (e[at(r, d)] - mu[at(r, d)]) / var[at(r, d)];
  pos /= static_cast<double>(rows) * dim;
  double neg = 0, pairs = 0;
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < rows; ++j) {
      if (mode == ClubNegatives::task && i / n != j / n) continue;
      pairs += 1;
      for (int d = 0; d < dim; ++d)
        neg += (e[at(j, d)] - mu[at(i, d)]) * (e[at(j, d)] - mu[at(i, d)]) / var[at(i, d)];
    }
  neg /= pairs * dim;
  return w * (neg - pos);
}

// central differences of f at x (in place, restored)
template <class F>
DVec numeric_grad(F f, DVec& x, double h = 1e-6) {
  DVec g(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double x0 = x[i], step = h * std::max(1.0, std::fabs(x0));
    x[i] = x0 + step;
    const double fp = f();
    x[i] = x0 - step;
    const double fm = f();
    x[i] = x0;
    g[i] = (fp - fm) / (2 * step);
  }
  return g;
}

std::vector<float> uniform_vec(csro::Rng& rng, std::size_t n, float lo, float hi) {
  std::vector<float> x(n);
  for (float& v : x) v = rng.uniform(lo, hi);
  return x;
}

}  // namespace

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

  TEST_CASE(
      "CLUB upper bound: both negative modes equal the brute-force pair sums, gradients central "
      "differences") {
    // (tasks, n, L); each task's rows get their own offset, so tasks differ as real ones do
    const int shapes[][3] = {{1, 1, 1}, {2, 1, 1}, {2, 3, 2}, {3, 4, 5}, {4, 5, 3}};
    csro::Rng rng(20240611, "test_club_modes", 0);
    for (const auto& s : shapes) {
      const int tasks = s[0], n = s[1], dim = s[2];
      CAPTURE(tasks);
      CAPTURE(n);
      CAPTURE(dim);
      const std::size_t cnt = static_cast<std::size_t>(tasks) * n * dim;
      std::vector<float> e = uniform_vec(rng, cnt, -1.0f, 1.0f),
                         mu = uniform_vec(rng, cnt, -1.0f, 1.0f);
      const std::vector<float> var = uniform_vec(rng, cnt, 0.1f, 2.0f);
      for (std::size_t i = 0; i < cnt; ++i) {
        const float offset = static_cast<float>(i / (static_cast<std::size_t>(n) * dim));
        e[i] += offset;
        mu[i] += offset;
      }
      DVec de(e.begin(), e.end());
      const DVec dmu(mu.begin(), mu.end()), dvar(var.begin(), var.end());
      const float w = 25.0f;
      for (const ClubNegatives mode : {ClubNegatives::task, ClubNegatives::batch}) {
        CAPTURE(static_cast<int>(mode));
        std::vector<float> grad(cnt);
        const float loss = L::club_upper_bound(tasks, n, dim, e.data(), mu.data(), var.data(), w,
                                               grad.data(), mode);
        const double want = club_brute(tasks, n, dim, de, dmu, dvar, w, mode);
        CHECK(loss == doctest::Approx(want).epsilon(1e-5).scale(1.0));
        const DVec num =
            numeric_grad([&] { return club_brute(tasks, n, dim, de, dmu, dvar, w, mode); }, de);
        double worst = 0, scale = 0;
        for (std::size_t i = 0; i < cnt; ++i) {
          worst = std::max(worst, std::fabs(grad[i] - num[i]));
          scale = std::max(scale, std::fabs(num[i]));
        }
        CAPTURE(worst);
        CAPTURE(scale);
        // (1, 1): the truth is 0, the float terms that cancel are of size w
        CHECK(worst <= 1e-4 * scale + 1e-5 * w);
      }
    }
  }

  TEST_CASE("loss fixture: CLUB negatives across the batch see what within-task ones cannot") {
    // two tasks of one row each, L = 1, q_psi exact on each: e = mu = (0, 2), var = (1, 1).
    // task: each task's one pair is its positive, neg = pos = 0, loss 0 and no gradient.
    // batch: pos = 0, neg = mean of the four pairs (e_j - mu_i)^2 / var_i = (0 + 4 + 4 + 0) / 4
    // = 2, loss 25 * 2 = 50; d neg / d e_j = 2 / 4 * sum_i (e_j - mu_i) / var_i: e_0 -> -1,
    // e_1 -> +1, times 25 (the positive term's gradient is 0 where e = mu)
    const float e[] = {0.0f, 2.0f}, mu[] = {0.0f, 2.0f}, var[] = {1.0f, 1.0f};
    float g[2];
    CHECK(L::club_upper_bound(2, 1, 1, e, mu, var, 25.0f, g, ClubNegatives::task) == 0.0f);
    CHECK(g[0] == 0.0f);
    CHECK(g[1] == 0.0f);
    CHECK(L::club_upper_bound(2, 1, 1, e, mu, var, 25.0f, g, ClubNegatives::batch) ==
          doctest::Approx(50.0f));
    CHECK(g[0] == doctest::Approx(-25.0f));
    CHECK(g[1] == doctest::Approx(25.0f));

    // one task: the two modes are the same pairs, and give the same bits
    csro::Rng rng(7, "test_club_one_task", 0);
    const int n = 9, dim = 4;
    const auto e1 = uniform_vec(rng, n * dim, -1.0f, 1.0f), mu1 = uniform_vec(rng, n * dim, -1, 1);
    const auto var1 = uniform_vec(rng, n * dim, 0.2f, 1.5f);
    std::vector<float> gt(n * dim), gb(n * dim);
    const float lt = L::club_upper_bound(1, n, dim, e1.data(), mu1.data(), var1.data(), 10.0f,
                                         gt.data(), ClubNegatives::task);
    const float lb = L::club_upper_bound(1, n, dim, e1.data(), mu1.data(), var1.data(), 10.0f,
                                         gb.data(), ClubNegatives::batch);
    CHECK(lt == lb);
    CHECK(gt == gb);
    CHECK(L::club_negatives_of("task") == ClubNegatives::task);
    CHECK(L::club_negatives_of("batch") == ClubNegatives::batch);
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

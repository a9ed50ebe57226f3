// Loss kernels against double-precision truth: forward values from the formulas in kernels.hpp,
// gradients by central differences of those formulas, CLUB against the explicit n^2 pairs.
// Bitwise agreement between variants is in test_math_kernels.cpp; here every variant is checked
// against the same truth so a shared mistake cannot hide.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "engine/core/rng.hpp"
#include "kernels/kernels.hpp"

namespace {

namespace kn = csro::kernels;
using kn::KernelTable;
using kn::Variant;
using Vec = std::vector<float>;
using DVec = std::vector<double>;

std::uint64_t test_seed() {
  if (const char* s = std::getenv("CSRO_TEST_SEED"); s && *s) return std::strtoull(s, nullptr, 0);
  return 20240611;
}

std::vector<const KernelTable*> all_tables() {
  std::vector<const KernelTable*> out;
  for (Variant v : {Variant::ref, Variant::avx2, Variant::avx512}) {
    if (const KernelTable* t = kn::table(v))
      out.push_back(t);
    else
      MESSAGE("kernel variant " << std::string(kn::name(v)) << " not available here: skipped");
  }
  return out;
}

Vec uniform_vec(csro::Rng& rng, std::size_t n, float lo, float hi) {
  Vec x(n);
  for (float& v : x) v = rng.uniform(lo, hi);
  return x;
}

DVec to_double(const Vec& v) {
  return DVec(v.begin(), v.end());
}

// central differences of f at x (in place, restored), step h * max(1, |x_i|)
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

// |got - want| <= rel * max|want| + abs, elementwise
void check_close(const Vec& got, const DVec& want, double rel, double abs = 0.0) {
  REQUIRE(got.size() == want.size());
  double scale = 0;
  for (double w : want) scale = std::max(scale, std::fabs(w));
  double worst = 0;
  std::size_t at = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const double err = std::fabs(double(got[i]) - want[i]);
    if (err > worst) worst = err, at = i;
  }
  CAPTURE(at);
  CAPTURE(worst);
  CAPTURE(scale);
  CHECK(worst <= rel * scale + abs);
}

// ---- double-precision truths --------------------------------------------------------------------
constexpr double kPi = 3.14159265358979323846;

// rlkit TanhNormal log-prob with the 1e-6 inside the squash log
double tanh_gaussian_loss(int rows, int dim, const DVec& mean, const DVec& log_std, const DVec& eps,
                          const DVec& ga, const DVec& gl, DVec* logp = nullptr) {
  double loss = 0;
  for (int r = 0; r < rows; ++r) {
    double lp = 0;
    for (int d = 0; d < dim; ++d) {
      const std::size_t i = static_cast<std::size_t>(r) * dim + d;
      const double u = mean[i] + std::exp(log_std[i]) * eps[i];
      const double a = std::tanh(u);
      lp += -0.5 * eps[i] * eps[i] - log_std[i] - 0.5 * std::log(2 * kPi) -
            std::log(1 - a * a + 1e-6);
      loss += ga[i] * a;
    }
    if (logp) (*logp)[r] = lp;
    loss += gl[r] * lp;
  }
  return loss;
}

double club_neg_brute(int n, int dim, const DVec& e, const DVec& mu, const DVec& var) {
  double s = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int d = 0; d < dim; ++d) {
        const double diff = e[j * dim + d] - mu[i * dim + d];
        s += diff * diff / var[i * dim + d];
      }
  return s / (double(n) * n * dim);
}
double club_pos(int n, int dim, const DVec& e, const DVec& mu, const DVec& var) {
  double s = 0;
  for (int k = 0; k < n * dim; ++k) s += (e[k] - mu[k]) * (e[k] - mu[k]) / var[k];
  return s / (double(n) * dim);
}

double focal_truth(int t, int dim, const DVec& z, const std::vector<std::int32_t>& ids) {
  double pos = 0, neg = 0;
  int n_pos = 0, n_neg = 0;
  for (int p = 0; p < t; ++p)
    for (int q = p + 1; q < t; ++q) {
      double m = 0;
      for (int d = 0; d < dim; ++d)
        m += (z[p * dim + d] - z[q * dim + d]) * (z[p * dim + d] - z[q * dim + d]);
      m /= dim;
      if (ids[p] == ids[q])
        pos += std::sqrt(m + 1e-3), ++n_pos;
      else
        neg += 1 / (m + 0.1), ++n_neg;
    }
  return pos / (n_pos + 1e-3) + neg / (n_neg + 1e-3);
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE(
      "tanh_gaussian forward matches the rlkit formula and backward matches finite differences") {
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    const int rows = 6, dim = 5;
    const std::size_t n = rows * dim;
    for (const KernelTable* t : all_tables()) {
      CAPTURE(std::string(kn::name(t->variant)));
      csro::Rng rng(seed, "test_loss_tanh_gaussian", 0);
      const Vec mean = uniform_vec(rng, n, -1.5f, 1.5f), log_std = uniform_vec(rng, n, -2.0f, 0.5f);
      Vec eps(n);
      for (float& v : eps) v = rng.normal();
      const Vec ga = uniform_vec(rng, n, -1.0f, 1.0f), gl = uniform_vec(rng, rows, -1.0f, 1.0f);
      Vec u(n), a(n), lp(rows);
      t->tanh_gaussian_forward(rows, dim, mean.data(), log_std.data(), eps.data(), u.data(),
                               a.data(), lp.data());

      DVec dm = to_double(mean), ds = to_double(log_std);
      const DVec de = to_double(eps), dga = to_double(ga), dgl = to_double(gl);
      DVec want_lp(rows);
      tanh_gaussian_loss(rows, dim, dm, ds, de, dga, dgl, &want_lp);
      check_close(lp, want_lp, 1e-5, 1e-5);
      for (std::size_t i = 0; i < n; ++i) {
        CHECK(u[i] == doctest::Approx(dm[i] + std::exp(ds[i]) * de[i]).epsilon(1e-5));
        CHECK(a[i] == doctest::Approx(std::tanh(double(u[i]))).epsilon(1e-5));
      }

      Vec gmean(n), glog_std(n);
      t->tanh_gaussian_backward(rows, dim, log_std.data(), eps.data(), a.data(), ga.data(),
                                gl.data(), gmean.data(), glog_std.data());
      auto loss = [&] { return tanh_gaussian_loss(rows, dim, dm, ds, de, dga, dgl); };
      check_close(gmean, numeric_grad(loss, dm), 2e-3, 1e-5);
      check_close(glog_std, numeric_grad(loss, ds), 2e-3, 1e-5);

      // null gradients count as zero
      Vec gm0(n, 9.0f), gs0(n, 9.0f);
      t->tanh_gaussian_backward(rows, dim, log_std.data(), eps.data(), a.data(), nullptr, nullptr,
                                gm0.data(), gs0.data());
      for (std::size_t i = 0; i < n; ++i) {
        CHECK(gm0[i] == 0.0f);
        CHECK(gs0[i] == 0.0f);
      }
    }
  }

  TEST_CASE("tanh_gaussian stays finite when the action saturates") {
    // |u| large: 1 - a^2 = 0 and the 1e-6 keeps the log finite (rlkit's reason for it)
    const Vec mean = {30.0f, -30.0f, 9.0f, 0.0f}, log_std = {-20.0f, 2.0f, -5.0f, 2.0f};
    const Vec eps = {0.0f, 3.0f, -1.0f, 20.0f};
    for (const KernelTable* t : all_tables()) {
      Vec u(4), a(4), lp(1), gm(4), gs(4);
      const Vec ga = {1.0f, 1.0f, 1.0f, 1.0f}, gl = {1.0f};
      t->tanh_gaussian_forward(1, 4, mean.data(), log_std.data(), eps.data(), u.data(), a.data(),
                               lp.data());
      t->tanh_gaussian_backward(1, 4, log_std.data(), eps.data(), a.data(), ga.data(), gl.data(),
                                gm.data(), gs.data());
      CHECK(std::isfinite(lp[0]));
      for (int i = 0; i < 4; ++i) {
        CHECK(std::isfinite(gm[i]));
        CHECK(std::isfinite(gs[i]));
        CHECK(std::fabs(a[i]) <= 1.0f);
      }
    }
  }

  TEST_CASE("gaussian_nll values and gradients against double precision") {
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    const std::size_t n = 37;
    for (const KernelTable* t : all_tables()) {
      CAPTURE(std::string(kn::name(t->variant)));
      csro::Rng rng(seed, "test_loss_nll", 0);
      const Vec e = uniform_vec(rng, n, -1.0f, 1.0f), mu = uniform_vec(rng, n, -1.0f, 1.0f);
      const Vec var = uniform_vec(rng, n, 0.05f, 2.0f), g = uniform_vec(rng, n, -1.0f, 1.0f);
      DVec de = to_double(e), dmu = to_double(mu), dvar = to_double(var);
      const DVec dg = to_double(g);
      Vec nll(n);
      t->gaussian_nll_forward(n, e.data(), mu.data(), var.data(), nll.data());
      DVec want(n);
      for (std::size_t i = 0; i < n; ++i)
        want[i] = (de[i] - dmu[i]) * (de[i] - dmu[i]) / (2 * dvar[i]) + 0.5 * std::log(dvar[i]);
      check_close(nll, want, 1e-6, 1e-6);

      auto loss = [&] {
        double s = 0;
        for (std::size_t i = 0; i < n; ++i)
          s += dg[i] *
               ((de[i] - dmu[i]) * (de[i] - dmu[i]) / (2 * dvar[i]) + 0.5 * std::log(dvar[i]));
        return s;
      };
      Vec gmu(n), gvar(n);
      t->gaussian_nll_backward(n, e.data(), mu.data(), var.data(), g.data(), gmu.data(),
                               gvar.data());
      check_close(gmu, numeric_grad(loss, dmu), 1e-4, 1e-6);
      check_close(gvar, numeric_grad(loss, dvar), 1e-4, 1e-6);
      // grad = null means weight 1
      Vec gmu1(n), gvar1(n);
      t->gaussian_nll_backward(n, e.data(), mu.data(), var.data(), nullptr, gmu1.data(),
                               gvar1.data());
      for (std::size_t i = 0; i < n; ++i) {
        CHECK(gmu1[i] == doctest::Approx((dmu[i] - de[i]) / dvar[i]).epsilon(1e-5));
        CHECK(gvar1[i] ==
              doctest::Approx((1 - (de[i] - dmu[i]) * (de[i] - dmu[i]) / dvar[i]) / (2 * dvar[i]))
                  .epsilon(1e-4)
                  .scale(1.0));
      }
    }
  }

  TEST_CASE(
      "club_terms equals the brute-force n^2 pair sum and its gradient matches finite "
      "differences") {
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    const int shapes[][2] = {{1, 1}, {3, 2}, {8, 5}, {12, 20}, {17, 9}};
    for (const KernelTable* t : all_tables()) {
      CAPTURE(std::string(kn::name(t->variant)));
      csro::Rng rng(seed, "test_loss_club", 0);
      for (const auto& s : shapes) {
        const int n = s[0], dim = s[1];
        CAPTURE(n);
        CAPTURE(dim);
        const std::size_t cnt = static_cast<std::size_t>(n) * dim;
        const Vec e = uniform_vec(rng, cnt, -1.0f, 1.0f), mu = uniform_vec(rng, cnt, -1.0f, 1.0f);
        const Vec var = uniform_vec(rng, cnt, 0.1f, 2.0f);
        const float scale = 7.0f;
        float pos = 0, neg = 0;
        Vec grad(cnt);
        t->club_terms(n, dim, e.data(), mu.data(), var.data(), scale, &pos, &neg, grad.data());
        DVec de = to_double(e);
        const DVec dmu = to_double(mu), dvar = to_double(var);
        CHECK(pos == doctest::Approx(club_pos(n, dim, de, dmu, dvar)).epsilon(1e-5));
        CHECK(neg == doctest::Approx(club_neg_brute(n, dim, de, dmu, dvar)).epsilon(1e-5));
        auto loss = [&] {
          return scale * (club_neg_brute(n, dim, de, dmu, dvar) - club_pos(n, dim, de, dmu, dvar));
        };
        check_close(grad, numeric_grad(loss, de), 1e-4, 1e-7);
      }
    }
  }

  TEST_CASE("club_terms keeps its accuracy when embeddings sit far from zero") {
    // the centred closed form: a common offset of 100 must not cost more than a few ulp of neg
    const int n = 16, dim = 4;
    csro::Rng rng(test_seed(), "test_loss_club_offset", 0);
    Vec e = uniform_vec(rng, n * dim, -1.0f, 1.0f), mu = uniform_vec(rng, n * dim, -1.0f, 1.0f);
    const Vec var = uniform_vec(rng, n * dim, 0.5f, 1.0f);
    for (float& v : e) v += 100.0f;
    for (float& v : mu) v += 100.0f;
    for (const KernelTable* t : all_tables()) {
      float pos = 0, neg = 0;
      t->club_terms(n, dim, e.data(), mu.data(), var.data(), 1.0f, &pos, &neg, nullptr);
      CHECK(neg ==
            doctest::Approx(club_neg_brute(n, dim, to_double(e), to_double(mu), to_double(var)))
                .epsilon(1e-4));
      CHECK(pos == doctest::Approx(club_pos(n, dim, to_double(e), to_double(mu), to_double(var)))
                       .epsilon(1e-4));
    }
  }

  TEST_CASE("club_terms with no rows writes zeros") {
    for (const KernelTable* t : all_tables()) {
      float pos = 1, neg = 1;
      t->club_terms(0, 5, nullptr, nullptr, nullptr, 1.0f, &pos, &neg, nullptr);
      CHECK(pos == 0.0f);
      CHECK(neg == 0.0f);
    }
  }

  TEST_CASE("focal_loss matches CSRO FOCAL_z_loss and its gradient matches finite differences") {
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    for (const KernelTable* t : all_tables()) {
      CAPTURE(std::string(kn::name(t->variant)));
      csro::Rng rng(seed, "test_loss_focal", 0);
      for (int ids_mode = 0; ids_mode < 2; ++ids_mode) {
        CAPTURE(ids_mode);
        const int tt = 9, dim = 20;
        const Vec z = uniform_vec(rng, static_cast<std::size_t>(tt) * dim, -1.0f, 1.0f);
        std::vector<std::int32_t> ids(tt);
        for (int i = 0; i < tt; ++i) ids[i] = ids_mode == 0 ? i : i % 3;
        const float scale = 10.0f;
        Vec grad(z.size());
        const float l = t->focal_loss(tt, dim, z.data(), ids.data(), scale, grad.data());
        DVec dz = to_double(z);
        CHECK(l == doctest::Approx(focal_truth(tt, dim, dz, ids)).epsilon(1e-5));
        auto loss = [&] { return scale * focal_truth(tt, dim, dz, ids); };
        check_close(grad, numeric_grad(loss, dz), 1e-4, 1e-7);
      }
      // the dead-POS case of CSRO (distinct tasks): 16 tasks, 120 negative pairs
      std::vector<std::int32_t> ids(16);
      for (int i = 0; i < 16; ++i) ids[i] = i;
      const Vec z(16 * 20, 0.0f);  // all equal: every m = 0, each pair adds 1 / 0.1
      const float l = t->focal_loss(16, 20, z.data(), ids.data(), 1.0f, nullptr);
      CHECK(l == doctest::Approx(120.0 * 10.0 / (120.0 + 1e-3)).epsilon(1e-6));
    }
  }
}

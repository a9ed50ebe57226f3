// Transcendental and loss kernels: every variant bitwise equal to ref ("property"), and ref
// against double-precision truth: accuracy bounds, extreme inputs, finite-difference gradients,
// brute-force CLUB pairs ("unit").
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "engine/core/rng.hpp"
#include "kernels/detail/parts.hpp"
#include "kernels/kernels.hpp"

namespace {

namespace kn = csro::kernels;
using kn::KernelTable;
using kn::Variant;
using Vec = std::vector<float>;

// fixed seed, overridable to reproduce a failure elsewhere
std::uint64_t test_seed() {
  if (const char* s = std::getenv("CSRO_TEST_SEED"); s && *s) return std::strtoull(s, nullptr, 0);
  return 20240611;
}

const KernelTable& ref_table() {
  return *kn::table(Variant::ref);
}

// the SIMD tables this CPU and build can run; the others are reported, not failed
std::vector<const KernelTable*> simd_tables() {
  std::vector<const KernelTable*> out;
  for (Variant v : {Variant::avx2, Variant::avx512}) {
    if (const KernelTable* t = kn::table(v)) {
      out.push_back(t);
    } else {
      MESSAGE("kernel variant " << std::string(kn::name(v)) << " not available here: skipped");
    }
  }
  return out;
}

// 0, 1, W-1, W, W+1, 2W+3 for W in {8, 16}, plus a few larger odd ones
std::vector<std::size_t> lengths(csro::Rng& rng) {
  std::vector<std::size_t> n = {0, 1, 7, 8, 9, 19, 15, 16, 17, 35, 64, 100};
  for (int i = 0; i < 3; ++i) n.push_back(1 + rng.below(700));
  return n;
}

bool same_bits(const Vec& a, const Vec& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}
bool same_bits(float a, float b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// index of the first differing float, for the failure message
std::size_t first_diff(const Vec& a, const Vec& b) {
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    if (!same_bits(a[i], b[i])) return i;
  return a.size();
}

// wide mix: moderate values, large magnitudes, tiny ones and a few specials
Vec mixed_inputs(csro::Rng& rng, std::size_t n) {
  static const float specials[] = {0.0f,   -0.0f,   1.0f,   -1.0f,   88.0f,    -88.0f,  87.5f,
                                   -87.5f, 1e30f,   -1e30f, FLT_MAX, -FLT_MAX, FLT_MIN, -FLT_MIN,
                                   1e-40f, -1e-40f, 0.55f,  -0.55f,  9.5f,     -9.5f};
  Vec x(n);
  for (std::size_t i = 0; i < n; ++i) {
    switch (rng.below(4)) {
      case 0:
        x[i] = rng.uniform(-6.0f, 6.0f);
        break;
      case 1:
        x[i] = rng.uniform(-100.0f, 100.0f);
        break;
      case 2:
        x[i] = std::ldexp(rng.uniform(-1.0f, 1.0f), static_cast<int>(rng.range(-40, 20)));
        break;
      default:
        x[i] = specials[rng.below(sizeof specials / sizeof specials[0])];
        break;
    }
  }
  return x;
}

Vec uniform_vec(csro::Rng& rng, std::size_t n, float lo, float hi) {
  Vec x(n);
  for (float& v : x) v = rng.uniform(lo, hi);
  return x;
}

using Unary = void (*)(std::size_t, const float*, float*);
struct UnaryOp {
  const char* name;
  Unary KernelTable::*fn;
};
const UnaryOp kUnary[] = {{"exp", &KernelTable::exp},
                          {"log", &KernelTable::log},
                          {"tanh", &KernelTable::tanh},
                          {"softplus", &KernelTable::softplus},
                          {"log_sigmoid", &KernelTable::log_sigmoid},
                          {"sigmoid", &KernelTable::sigmoid}};

// error of y against a double truth in units of the float ulp at the truth
double ulp_error(float y, double truth) {
  const double a = std::fabs(truth);
  const double ulp = a < FLT_MIN ? std::ldexp(1.0, -149) : std::ldexp(1.0, std::ilogb(a) - 23);
  return std::fabs(double(y) - truth) / ulp;
}

}  // namespace

TEST_SUITE("property") {
  TEST_CASE("elementwise transcendentals: every variant bitwise equal to ref") {
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    csro::Rng rng(seed, "test_math_elementwise", 0);
    for (const KernelTable* t : simd_tables()) {
      CAPTURE(std::string(kn::name(t->variant)));
      for (const UnaryOp& op : kUnary) {
        CAPTURE(std::string(op.name));
        for (std::size_t n : lengths(rng)) {
          CAPTURE(n);
          const Vec x = mixed_inputs(rng, n);
          // sentinels past the end catch a tail that writes too far
          Vec want(n + 16, -7.0f), got(n + 16, -7.0f);
          (ref_table().*op.fn)(n, x.data(), want.data());
          (t->*op.fn)(n, x.data(), got.data());
          CAPTURE(first_diff(want, got));
          CHECK(same_bits(want, got));
          // in place gives the same bits
          Vec inplace = x;
          (t->*op.fn)(n, inplace.data(), inplace.data());
          want.resize(n);
          CHECK(same_bits(want, inplace));
        }
      }
    }
  }

  TEST_CASE("the tanh used by the gemm epilogue is the table tanh") {
    // dense kernels call tanh_<variant>; the table entry must be that same function
    CHECK((ref_table().tanh == &kn::detail::tanh_ref));
    const Vec x = {-3.0f, -0.5f, 0.0f, 0.25f, 0.55f, 2.0f, 40.0f};
    Vec want(x.size());
    ref_table().tanh(x.size(), x.data(), want.data());
    for (const KernelTable* t : simd_tables()) {
      Vec got(x.size());
      t->tanh(x.size(), x.data(), got.data());
      CHECK(same_bits(want, got));
#if defined(CSRO_HAVE_AVX2)
      if (t->variant == Variant::avx2) CHECK((t->tanh == &kn::detail::tanh_avx2));
#endif
#if defined(CSRO_HAVE_AVX512)
      if (t->variant == Variant::avx512) CHECK((t->tanh == &kn::detail::tanh_avx512));
#endif
    }
  }

  TEST_CASE("tanh_gaussian forward and backward: every variant bitwise equal to ref") {
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    csro::Rng rng(seed, "test_math_tanh_gaussian", 0);
    const int shapes[][2] = {{0, 3},  {3, 0},  {1, 1},  {1, 7}, {1, 8},  {1, 9},  {2, 15},
                             {1, 16}, {3, 17}, {2, 35}, {5, 6}, {64, 6}, {37, 2}, {9, 20}};
    for (const KernelTable* t : simd_tables()) {
      CAPTURE(std::string(kn::name(t->variant)));
      for (const auto& s : shapes) {
        const int rows = s[0], dim = s[1];
        CAPTURE(rows);
        CAPTURE(dim);
        const std::size_t n = static_cast<std::size_t>(rows) * dim;
        const Vec mean = uniform_vec(rng, n, -3.0f, 3.0f),
                  log_std = uniform_vec(rng, n, -20.0f, 2.0f);
        Vec eps(n);
        for (float& v : eps) v = rng.normal();
        Vec u0(n), a0(n), lp0(rows), u1(n), a1(n), lp1(rows);
        ref_table().tanh_gaussian_forward(rows, dim, mean.data(), log_std.data(), eps.data(),
                                          u0.data(), a0.data(), lp0.data());
        t->tanh_gaussian_forward(rows, dim, mean.data(), log_std.data(), eps.data(), u1.data(),
                                 a1.data(), lp1.data());
        CHECK(same_bits(u0, u1));
        CHECK(same_bits(a0, a1));
        CHECK(same_bits(lp0, lp1));

        const Vec ga = uniform_vec(rng, n, -1.0f, 1.0f), gl = uniform_vec(rng, rows, -1.0f, 1.0f);
        for (int mode = 0; mode < 4; ++mode) {
          CAPTURE(mode);
          const float* pga = (mode & 1) ? ga.data() : nullptr;
          const float* pgl = (mode & 2) ? gl.data() : nullptr;
          Vec gm0(n), gs0(n), gm1(n), gs1(n);
          ref_table().tanh_gaussian_backward(rows, dim, log_std.data(), eps.data(), a0.data(), pga,
                                             pgl, gm0.data(), gs0.data());
          t->tanh_gaussian_backward(rows, dim, log_std.data(), eps.data(), a0.data(), pga, pgl,
                                    gm1.data(), gs1.data());
          CHECK(same_bits(gm0, gm1));
          CHECK(same_bits(gs0, gs1));
        }
      }
    }
  }

  TEST_CASE("gaussian_nll forward and backward: every variant bitwise equal to ref") {
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    csro::Rng rng(seed, "test_math_nll", 0);
    for (const KernelTable* t : simd_tables()) {
      CAPTURE(std::string(kn::name(t->variant)));
      for (std::size_t n : lengths(rng)) {
        CAPTURE(n);
        const Vec e = uniform_vec(rng, n, -1.0f, 1.0f), mu = uniform_vec(rng, n, -2.0f, 2.0f);
        Vec var(n);
        for (float& v : var)
          v = std::ldexp(rng.uniform(0.5f, 1.0f), static_cast<int>(rng.range(-20, 6)));
        const Vec g = uniform_vec(rng, n, -2.0f, 2.0f);
        Vec l0(n + 16, 3.0f), l1(n + 16, 3.0f);
        ref_table().gaussian_nll_forward(n, e.data(), mu.data(), var.data(), l0.data());
        t->gaussian_nll_forward(n, e.data(), mu.data(), var.data(), l1.data());
        CHECK(same_bits(l0, l1));
        for (const float* pg : {static_cast<const float*>(nullptr), g.data()}) {
          Vec gm0(n + 16, 3.0f), gv0(n + 16, 3.0f), gm1(n + 16, 3.0f), gv1(n + 16, 3.0f);
          ref_table().gaussian_nll_backward(n, e.data(), mu.data(), var.data(), pg, gm0.data(),
                                            gv0.data());
          t->gaussian_nll_backward(n, e.data(), mu.data(), var.data(), pg, gm1.data(), gv1.data());
          CHECK(same_bits(gm0, gm1));
          CHECK(same_bits(gv0, gv1));
        }
      }
    }
  }

  TEST_CASE("club_terms: every variant bitwise equal to ref") {
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    csro::Rng rng(seed, "test_math_club", 0);
    const int dims[] = {1, 7, 8, 9, 15, 16, 17, 19, 20, 35};
    const int ns[] = {0, 1, 2, 5, 33};
    for (const KernelTable* t : simd_tables()) {
      CAPTURE(std::string(kn::name(t->variant)));
      for (int n : ns) {
        for (int dim : dims) {
          CAPTURE(n);
          CAPTURE(dim);
          const std::size_t cnt = static_cast<std::size_t>(n) * dim;
          const Vec e = uniform_vec(rng, cnt, -1.0f, 1.0f), mu = uniform_vec(rng, cnt, -1.0f, 1.0f);
          const Vec var = uniform_vec(rng, cnt, 0.05f, 3.0f);
          const float scale = rng.uniform(0.5f, 30.0f);
          float p0 = -1, q0 = -1, p1 = -2, q1 = -2;
          Vec g0(cnt + 16, 5.0f), g1(cnt + 16, 5.0f);
          ref_table().club_terms(n, dim, e.data(), mu.data(), var.data(), scale, &p0, &q0,
                                 g0.data());
          t->club_terms(n, dim, e.data(), mu.data(), var.data(), scale, &p1, &q1, g1.data());
          CHECK(same_bits(p0, p1));
          CHECK(same_bits(q0, q1));
          CHECK(same_bits(g0, g1));
          t->club_terms(n, dim, e.data(), mu.data(), var.data(), scale, &p1, &q1, nullptr);
          CHECK(same_bits(p0, p1));
          CHECK(same_bits(q0, q1));
        }
      }
    }
  }

  TEST_CASE("focal_loss: every variant bitwise equal to ref") {
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    csro::Rng rng(seed, "test_math_focal", 0);
    const int dims[] = {1, 7, 8, 9, 15, 16, 17, 19, 20, 35};
    const int ts[] = {0, 1, 2, 5, 16};
    for (const KernelTable* t : simd_tables()) {
      CAPTURE(std::string(kn::name(t->variant)));
      for (int tt : ts) {
        for (int dim : dims) {
          for (int ids_mode = 0; ids_mode < 2; ++ids_mode) {
            CAPTURE(tt);
            CAPTURE(dim);
            CAPTURE(ids_mode);
            const std::size_t cnt = static_cast<std::size_t>(tt) * dim;
            const Vec z = uniform_vec(rng, cnt, -1.0f, 1.0f);
            // distinct ids (the CSRO case) or a few repeats (exercises the POS branch)
            std::vector<std::int32_t> ids(tt);
            for (int i = 0; i < tt; ++i)
              ids[i] = ids_mode == 0 ? i : static_cast<std::int32_t>(rng.below(3));
            const float scale = rng.uniform(0.5f, 10.0f);
            Vec g0(cnt + 16, 5.0f), g1(cnt + 16, 5.0f);
            const float l0 =
                ref_table().focal_loss(tt, dim, z.data(), ids.data(), scale, g0.data());
            const float l1 = t->focal_loss(tt, dim, z.data(), ids.data(), scale, g1.data());
            CHECK(same_bits(l0, l1));
            CHECK(same_bits(g0, g1));
            CHECK(same_bits(l0, t->focal_loss(tt, dim, z.data(), ids.data(), scale, nullptr)));
          }
        }
      }
    }
  }
}

namespace {

// all variants available here, ref first
std::vector<const KernelTable*> all_tables() {
  std::vector<const KernelTable*> out = {&ref_table()};
  for (Variant v : {Variant::avx2, Variant::avx512})
    if (const KernelTable* t = kn::table(v)) out.push_back(t);
  return out;
}

float apply1(const KernelTable& t, Unary KernelTable::*fn, float x) {
  float y;
  (t.*fn)(1, &x, &y);
  return y;
}

// accuracy sweep of one unary kernel over [lo, hi]: geometric spacing in magnitude (both signs
// when lo < 0) plus uniform spacing; returns the max ulp error against the double truth
double max_ulp(Unary fn, double lo, double hi, const std::function<double(double)>& truth,
               double* where = nullptr) {
  Vec x;
  const int kSteps = 200000;
  for (int i = 0; i <= kSteps; ++i) x.push_back(static_cast<float>(lo + (hi - lo) * i / kSteps));
  auto geometric = [&](double a, double b, double sign) {
    for (int i = 0; i <= kSteps; ++i)
      x.push_back(static_cast<float>(sign * a * std::pow(b / a, double(i) / kSteps)));
  };
  if (hi > 0) geometric(std::max(lo, double(FLT_MIN)), hi, 1.0);
  if (lo < 0) geometric(std::max(-hi, double(FLT_MIN)), -lo, -1.0);
  x.erase(std::remove_if(x.begin(), x.end(), [&](float v) { return v < lo || v > hi; }), x.end());
  Vec y(x.size());
  fn(x.size(), x.data(), y.data());
  double worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double u = ulp_error(y[i], truth(double(x[i])));
    if (u > worst) {
      worst = u;
      if (where) *where = x[i];
    }
  }
  return worst;
}

double softplus_d(double x) {
  return x > 0 ? x + std::log1p(std::exp(-x)) : std::log1p(std::exp(x));
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("transcendentals meet the accuracy bounds written in math.hpp") {
    const KernelTable& t = ref_table();
    double at = 0;
    // exp: 1.5 ulp inside the clamp
    CHECK(max_ulp(
              t.exp, -87.3, 88.7, [](double x) { return std::exp(x); }, &at) <= 1.5);
    CAPTURE(at);
    // log: 1.5 ulp over all positive normal floats
    CHECK(max_ulp(
              t.log, FLT_MIN, FLT_MAX, [](double x) { return std::log(x); }, &at) <= 1.5);
    // tanh: 2 ulp (relative) everywhere
    CHECK(max_ulp(
              t.tanh, -30.0, 30.0, [](double x) { return std::tanh(x); }, &at) <= 2.0);
    // softplus 3.5 ulp for x >= -87.3, log_sigmoid mirrored, sigmoid 3 ulp
    CHECK(max_ulp(t.softplus, -87.3, 1e30, softplus_d, &at) <= 3.5);
    CHECK(max_ulp(
              t.log_sigmoid, -1e30, 87.3, [](double x) { return -softplus_d(-x); }, &at) <= 3.5);
    CHECK(max_ulp(
              t.sigmoid, -87.3, 1e30, [](double x) { return 1.0 / (1.0 + std::exp(-x)); }, &at) <=
          3.0);
    // tanh's absolute error stays below 1e-7 too
    Vec x, y;
    for (int i = -40000; i <= 40000; ++i) x.push_back(static_cast<float>(i) * 2.5e-4f);
    y.resize(x.size());
    t.tanh(x.size(), x.data(), y.data());
    double worst_abs = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
      worst_abs = std::max(worst_abs, std::fabs(double(y[i]) - std::tanh(double(x[i]))));
    CHECK(worst_abs <= 1e-7);
  }

  TEST_CASE("log1p path of softplus is accurate for tiny arguments") {
    // softplus(x) ~ e^x for very negative x: the u = 1 + y trick must not lose it to rounding
    const KernelTable& t = ref_table();
    for (float x : {-17.0f, -30.0f, -60.0f, -80.0f}) {
      CAPTURE(x);
      CHECK(ulp_error(apply1(t, &KernelTable::softplus, x), softplus_d(x)) <= 3.0);
      CHECK(ulp_error(apply1(t, &KernelTable::sigmoid, x), 1.0 / (1.0 + std::exp(-double(x)))) <=
            3.0);
    }
  }

  TEST_CASE("transcendentals stay finite and saturate cleanly on extreme inputs") {
    const float extremes[] = {1e30f,  -1e30f,  88.0f,    -88.0f,  87.5f,    -87.5f, 88.7f,
                              -87.3f, 89.0f,   -89.0f,   1e-40f,  -1e-40f,  1e-45f, 0.0f,
                              -0.0f,  FLT_MAX, -FLT_MAX, FLT_MIN, -FLT_MIN, 0.55f,  -0.55f};
    for (const KernelTable* t : all_tables()) {
      CAPTURE(std::string(kn::name(t->variant)));
      for (const UnaryOp& op : kUnary) {
        for (float x : extremes) {
          CAPTURE(std::string(op.name));
          CAPTURE(x);
          const float y = apply1(*t, op.fn, x);
          CHECK_FALSE(y != y);  // doctest::IsNaN for float
          CHECK(doctest::IsNaN<float>(y) == doctest::IsNaN<float>(0.0f));
          CHECK(std::isfinite(y));
        }
      }
      // saturation values
      CHECK(apply1(*t, &KernelTable::tanh, 1e30f) == 1.0f);
      CHECK(apply1(*t, &KernelTable::tanh, -1e30f) == -1.0f);
      CHECK(apply1(*t, &KernelTable::tanh, 10.0f) == 1.0f);
      CHECK(apply1(*t, &KernelTable::sigmoid, 1e30f) == 1.0f);
      CHECK(apply1(*t, &KernelTable::sigmoid, -1e30f) <= 1.3e-38f);
      CHECK(apply1(*t, &KernelTable::sigmoid, -1e30f) >= 0.0f);
      CHECK(apply1(*t, &KernelTable::softplus, 1e30f) == 1e30f);
      CHECK(apply1(*t, &KernelTable::softplus, -1e30f) <= 1.3e-38f);
      CHECK(apply1(*t, &KernelTable::log_sigmoid, -1e30f) == -1e30f);
      CHECK(apply1(*t, &KernelTable::log_sigmoid, 1e30f) >= -1.3e-38f);
      CHECK(apply1(*t, &KernelTable::exp, 1e30f) == apply1(*t, &KernelTable::exp, 88.7f));
      CHECK(apply1(*t, &KernelTable::exp, 1e30f) > 3.3e38f);
      CHECK(apply1(*t, &KernelTable::exp, -1e30f) >= FLT_MIN);
      CHECK(apply1(*t, &KernelTable::exp, 0.0f) == 1.0f);
      CHECK(apply1(*t, &KernelTable::log, 1.0f) == 0.0f);
      CHECK(apply1(*t, &KernelTable::log, 0.0f) == apply1(*t, &KernelTable::log, FLT_MIN));
      CHECK(apply1(*t, &KernelTable::log, -5.0f) == apply1(*t, &KernelTable::log, FLT_MIN));
      CHECK(apply1(*t, &KernelTable::tanh, -0.0f) == 0.0f);
      CHECK(std::signbit(apply1(*t, &KernelTable::tanh, -0.0f)));
    }
  }

  TEST_CASE("transcendentals are monotone over a dense sweep") {
    // exp/log/tanh/softplus/log_sigmoid/sigmoid are all non-decreasing; sweep a sorted grid through
    // the branch points (tanh 0.55, log's sqrt(2) split, exp's range steps) and the clamps
    Vec x;
    for (int i = -1000000; i <= 1000000; ++i)
      x.push_back(static_cast<float>(i) * 1e-4f);                                  // [-100, 100]
    for (float v = 0.5f; v < 0.6f; v = std::nextafter(v, 1.0f)) x.push_back(v);    // tanh switch
    for (float v = 1.41f; v < 1.42f; v = std::nextafter(v, 2.0f)) x.push_back(v);  // log split
    for (float v = 1e-30f; v < 1e30f; v *= 1.001f) x.push_back(v);
    x.push_back(FLT_MAX);
    x.push_back(-FLT_MAX);
    std::sort(x.begin(), x.end());
    Vec y(x.size());
    for (const KernelTable* t : all_tables()) {
      CAPTURE(std::string(kn::name(t->variant)));
      for (const UnaryOp& op : kUnary) {
        CAPTURE(std::string(op.name));
        (t->*op.fn)(x.size(), x.data(), y.data());
        // softplus and log_sigmoid add two rounded terms and may dip by one ulp (math.hpp)
        const bool composite =
            op.fn == &KernelTable::softplus || op.fn == &KernelTable::log_sigmoid;
        std::size_t bad = 0, first_bad = 0;
        for (std::size_t i = 1; i < x.size(); ++i) {
          // log is only meaningful (and monotone) on positive inputs
          if (op.fn == &KernelTable::log && x[i - 1] <= 0.0f) continue;
          const float floor = composite ? std::nextafter(y[i - 1], -FLT_MAX) : y[i - 1];
          if (y[i] < floor) {
            if (bad++ == 0) first_bad = i;
          }
        }
        CAPTURE(bad);
        CAPTURE(x[first_bad]);
        CHECK(bad == 0);
      }
    }
  }
}

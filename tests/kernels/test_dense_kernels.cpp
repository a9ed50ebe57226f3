// Dense-layer and optimizer kernels: every available SIMD variant against the scalar reference,
// bit for bit, on random shapes that include the awkward lengths 0, 1, W-1, W, W+1, 2W+3 for the
// AVX2 (W = 8) and AVX-512 (W = 16) widths; plus the reference against plain double-precision
// arithmetic, so that "equal to ref" also means "right".
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "engine/core/rng.hpp"
#include "kernels/kernels.hpp"

namespace {

using csro::Rng;
using csro::kernels::Act;
using csro::kernels::AdamArgs;
using csro::kernels::GemmArgs;
using csro::kernels::KernelTable;
using csro::kernels::Variant;

// fixed seed, CSRO_TEST_SEED overrides it to explore
std::uint64_t test_seed() {
  if (const char* s = std::getenv("CSRO_TEST_SEED"); s && *s) return std::strtoull(s, nullptr, 10);
  return 20240611;
}

// 0, 1, W-1, W, W+1, 2W+3 for W = 8 and 16
const std::vector<int> kAwkward = {0, 1, 7, 8, 9, 19, 15, 16, 17, 35};
constexpr float kSentinel = -12345.0f;

const KernelTable& ref_table() {
  return *csro::kernels::table(Variant::ref);
}

// the SIMD tables this CPU and build offer; the others are reported, not failed
std::vector<const KernelTable*> simd_tables() {
  std::vector<const KernelTable*> out;
  for (Variant v : {Variant::avx2, Variant::avx512}) {
    if (const KernelTable* t = csro::kernels::table(v))
      out.push_back(t);
    else
      MESSAGE("kernel variant " << csro::kernels::name(v) << " not available here: skipped");
  }
  return out;
}

void fill(Rng& rng, std::vector<float>& x, float lo = -1.0f, float hi = 1.0f) {
  for (float& e : x) e = rng.uniform(lo, hi);
}

bool same_bits(const std::vector<float>& x, const std::vector<float>& y) {
  return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(float)) == 0;
}

const char* act_name(Act a) {
  switch (a) {
    case Act::identity:
      return "identity";
    case Act::relu:
      return "relu";
    case Act::tanh:
      return "tanh";
  }
  return "?";
}

enum class Init { zero, bias, accumulate };
enum class Form { forward, transposed };  // A = X, or A = X^T (the weight-gradient call)

// One gemm problem with padded leading dimensions (the padding must come back untouched).
struct GemmCase {
  int m, n, k;
  Act act;
  Init init;
  Form form;
  std::vector<float> a, b, c0, bias;
  std::ptrdiff_t lda = 0, ldb = 0, ldc = 0;

  GemmCase(Rng& rng, int m_, int n_, int k_, Act act_, Init init_, Form form_)
      : m(m_), n(n_), k(k_), act(act_), init(init_), form(form_) {
    ldb = n + 3;
    ldc = n + 5;
    if (form == Form::forward) {
      lda = k + 2;  // A is m x k
      a.resize(static_cast<std::size_t>(m) * static_cast<std::size_t>(lda) + 1);
    } else {
      lda = m + 2;  // X is k x m, A = X^T
      a.resize(static_cast<std::size_t>(k) * static_cast<std::size_t>(lda) + 1);
    }
    fill(rng, a);
    b.resize(static_cast<std::size_t>(k) * static_cast<std::size_t>(ldb) + 1);
    fill(rng, b);
    c0.assign(static_cast<std::size_t>(m) * static_cast<std::size_t>(ldc) + 1, kSentinel);
    if (init == Init::accumulate)
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < n; ++j) c0[static_cast<std::size_t>(i * ldc + j)] = rng.uniform(-1, 1);
    bias.resize(static_cast<std::size_t>(n) + 1);
    fill(rng, bias);
  }

  GemmArgs args(std::vector<float>& c) const {
    GemmArgs g;
    g.m = m;
    g.n = n;
    g.k = k;
    g.a = a.data();
    if (form == Form::forward) {
      g.a_row_stride = lda;
      g.a_col_stride = 1;
    } else {
      g.a_row_stride = 1;
      g.a_col_stride = lda;
    }
    g.b = b.data();
    g.ldb = ldb;
    g.c = c.data();
    g.ldc = ldc;
    g.bias = init == Init::bias ? bias.data() : nullptr;
    g.accumulate = init == Init::accumulate;
    g.act = act;
    return g;
  }

  std::vector<float> run(const KernelTable& t) const {
    std::vector<float> c = c0;
    t.gemm(args(c));
    return c;
  }

  float a_at(int i, int p) const {
    return form == Form::forward ? a[static_cast<std::size_t>(i * lda + p)]
                                 : a[static_cast<std::size_t>(p * lda + i)];
  }
};

// every variant equals ref on this case, and ref left the padding alone
void check_gemm_case(const GemmCase& gc, const std::vector<const KernelTable*>& simd) {
  CAPTURE(gc.m);
  CAPTURE(gc.n);
  CAPTURE(gc.k);
  CAPTURE(act_name(gc.act));
  CAPTURE(static_cast<int>(gc.init));
  CAPTURE(static_cast<int>(gc.form));
  const std::vector<float> want = gc.run(ref_table());
  bool pad_ok = true;
  for (std::size_t e = 0; e < want.size(); ++e) {
    const bool inside = e < static_cast<std::size_t>(gc.m) * static_cast<std::size_t>(gc.ldc) &&
                        static_cast<std::ptrdiff_t>(e) % gc.ldc < gc.n;
    if (!inside && want[e] != kSentinel) pad_ok = false;
  }
  CHECK(pad_ok);
  for (const KernelTable* t : simd) {
    CAPTURE(csro::kernels::name(t->variant));
    CHECK(same_bits(gc.run(*t), want));
  }
}

const Act kActs[] = {Act::identity, Act::relu, Act::tanh};
const Init kInits[] = {Init::zero, Init::bias, Init::accumulate};
const Form kForms[] = {Form::forward, Form::transposed};

}  // namespace

TEST_SUITE("property") {
  TEST_CASE("gemm variants equal ref bitwise on awkward lengths of M N and K") {
    const auto simd = simd_tables();
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    Rng rng(seed, "test_dense_gemm_awkward", 0);
    // sweep each dimension over the awkward lengths, the other two random; every act/init/form
    for (int dim = 0; dim < 3; ++dim)
      for (int len : kAwkward)
        for (Act act : kActs)
          for (Init init : kInits)
            for (Form form : kForms) {
              int mnk[3] = {1 + static_cast<int>(rng.below(40)),
                            1 + static_cast<int>(rng.below(70)),
                            1 + static_cast<int>(rng.below(40))};
              mnk[dim] = len;
              check_gemm_case(GemmCase(rng, mnk[0], mnk[1], mnk[2], act, init, form), simd);
            }
  }

  TEST_CASE("gemm variants equal ref bitwise on random and layer-sized shapes") {
    const auto simd = simd_tables();
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    Rng rng(seed, "test_dense_gemm_random", 0);
    for (int rep = 0; rep < 24; ++rep) {
      const int m = static_cast<int>(rng.below(90)), n = static_cast<int>(rng.below(150)),
                k = static_cast<int>(rng.below(90));
      check_gemm_case(
          GemmCase(rng, m, n, k, kActs[rep % 3], kInits[(rep / 3) % 3], kForms[(rep / 9) % 2]),
          simd);
    }
    // shapes of the real nets, K past one K block (256), M past one M block (192) and N past
    // one column panel
    check_gemm_case(GemmCase(rng, 13, 200, 47, Act::relu, Init::bias, Form::forward), simd);
    check_gemm_case(GemmCase(rng, 7, 12, 256, Act::identity, Init::bias, Form::forward), simd);
    check_gemm_case(GemmCase(rng, 9, 1, 256, Act::identity, Init::bias, Form::forward), simd);
    check_gemm_case(GemmCase(rng, 47, 40, 300, Act::tanh, Init::accumulate, Form::transposed),
                    simd);
    check_gemm_case(GemmCase(rng, 20, 257, 531, Act::relu, Init::bias, Form::transposed), simd);
    check_gemm_case(GemmCase(rng, 46, 1, 600, Act::identity, Init::zero, Form::transposed), simd);
    check_gemm_case(GemmCase(rng, 200, 70, 20, Act::relu, Init::bias, Form::forward), simd);
    check_gemm_case(GemmCase(rng, 391, 17, 270, Act::identity, Init::accumulate, Form::transposed),
                    simd);
  }

  TEST_CASE("gemm with few rows across wide N equals ref bitwise") {
    // M below one 6-row tile (and the rows left over after them) runs wide tiles across N
    const auto simd = simd_tables();
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    Rng rng(seed, "test_dense_gemm_few_rows", 0);
    const int ms[] = {1, 2, 3, 4, 5, 7, 8, 11, 13};
    const int ns[] = {2, 15, 16, 17, 63, 100, 129, 255, 256, 257, 300, 513};
    int rep = 0;
    for (int m : ms)
      for (int n : ns) {
        const int k = rep % 4 == 0 ? 300 : 1 + static_cast<int>(rng.below(40));
        check_gemm_case(
            GemmCase(rng, m, n, k, kActs[rep % 3], kInits[(rep / 3) % 3], kForms[(rep / 9) % 2]),
            simd);
        ++rep;
      }
  }

  TEST_CASE("gemm with N of 1 equals ref bitwise in both forms and both C strides") {
    // N = 1 vectorises across the rows of C: X^T form by plain loads, forward form by 16x16
    // (8x8) transposes of A; C is written through a stride (ldc = 6) or contiguously (ldc = 1)
    const auto simd = simd_tables();
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    Rng rng(seed, "test_dense_gemm_n1", 0);
    const int ms[] = {1, 2, 5, 7, 8, 9, 15, 16, 17, 31, 33, 63, 64, 65, 96, 97, 255, 256, 257, 300};
    const int ks[] = {1, 7, 8, 9, 15, 16, 17, 33, 300};
    int rep = 0;
    for (int m : ms)
      for (int k : ks)
        for (Form form : kForms) {
          GemmCase gc(rng, m, 1, k, kActs[rep % 3], kInits[(rep / 3) % 3], form);
          if (rep % 2 == 1) {
            gc.ldc = 1;
            gc.c0.assign(static_cast<std::size_t>(m) + 1, kSentinel);
            if (gc.init == Init::accumulate)
              for (int i = 0; i < m; ++i) gc.c0[static_cast<std::size_t>(i)] = rng.uniform(-1, 1);
          }
          CAPTURE(gc.ldc);
          check_gemm_case(gc, simd);
          ++rep;
        }
  }

  TEST_CASE("gemm X^T form with large K and several column blocks equals ref bitwise") {
    // the X^T form packs each 6-row tile of A per K block and per 256 columns of C
    const auto simd = simd_tables();
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    Rng rng(seed, "test_dense_gemm_xt_packed", 0);
    check_gemm_case(GemmCase(rng, 50, 300, 600, Act::identity, Init::accumulate, Form::transposed),
                    simd);
    check_gemm_case(GemmCase(rng, 12, 520, 257, Act::relu, Init::bias, Form::transposed), simd);
    check_gemm_case(GemmCase(rng, 6, 64, 1030, Act::tanh, Init::zero, Form::transposed), simd);
  }

  TEST_CASE("gemm X^T form equals the forward form on an explicit transpose bitwise") {
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    Rng rng(seed, "test_dense_gemm_xt", 0);
    std::vector<const KernelTable*> all = simd_tables();
    all.push_back(&ref_table());
    for (const KernelTable* t : all) {
      CAPTURE(csro::kernels::name(t->variant));
      const GemmCase xt(rng, 37, 45, 290, Act::relu, Init::accumulate, Form::transposed);
      // the same A copied as m x k rows
      GemmCase fw = xt;
      fw.form = Form::forward;
      fw.lda = xt.k + 1;
      fw.a.assign(static_cast<std::size_t>(xt.m) * static_cast<std::size_t>(fw.lda), 0.0f);
      csro::kernels::transpose(xt.k, xt.m, xt.a.data(), xt.lda, fw.a.data(), fw.lda);
      CHECK(same_bits(xt.run(*t), fw.run(*t)));
    }
  }

  TEST_CASE("gemm in two K halves with accumulate equals one call bitwise") {
    // the chain contract: storing and reloading the accumulator is exact
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    Rng rng(seed, "test_dense_gemm_ksplit", 0);
    std::vector<const KernelTable*> all = simd_tables();
    all.push_back(&ref_table());
    for (const KernelTable* t : all) {
      CAPTURE(csro::kernels::name(t->variant));
      const GemmCase whole(rng, 11, 35, 70, Act::identity, Init::bias, Form::forward);
      std::vector<float> split = whole.c0;
      GemmArgs g = whole.args(split);
      g.k = 33;
      t->gemm(g);
      g.a = whole.a.data() + 33;
      g.b = whole.b.data() + 33 * whole.ldb;
      g.k = whole.k - 33;
      g.bias = nullptr;
      g.accumulate = true;
      t->gemm(g);
      CHECK(same_bits(split, whole.run(*t)));
    }
  }

  TEST_CASE("colsum variants equal ref bitwise") {
    const auto simd = simd_tables();
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    Rng rng(seed, "test_dense_colsum", 0);
    std::vector<int> ns = kAwkward;
    ns.push_back(129);  // past one 8-vector block in both variants
    ns.push_back(256);
    for (int rows : {0, 1, 7, 16, 35, 300})
      for (int n : ns)
        for (bool accumulate : {false, true}) {
          CAPTURE(rows);
          CAPTURE(n);
          CAPTURE(accumulate);
          const std::ptrdiff_t ldx = n + 3;
          std::vector<float> x(static_cast<std::size_t>(rows) * static_cast<std::size_t>(ldx) + 1);
          fill(rng, x);
          std::vector<float> out0(static_cast<std::size_t>(n) + 4, kSentinel);
          for (int j = 0; j < n; ++j) out0[static_cast<std::size_t>(j)] = rng.uniform(-1, 1);
          std::vector<float> want = out0;
          ref_table().colsum(rows, n, x.data(), ldx, want.data(), accumulate);
          for (std::size_t j = static_cast<std::size_t>(n); j < want.size(); ++j)
            CHECK(want[j] == kSentinel);
          for (const KernelTable* t : simd) {
            CAPTURE(csro::kernels::name(t->variant));
            std::vector<float> got = out0;
            t->colsum(rows, n, x.data(), ldx, got.data(), accumulate);
            CHECK(same_bits(got, want));
          }
        }
  }

  TEST_CASE("act_backward variants equal ref bitwise and in place") {
    const auto simd = simd_tables();
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    Rng rng(seed, "test_dense_act_backward", 0);
    std::vector<int> counts = kAwkward;
    counts.push_back(1000);
    for (Act act : kActs)
      for (int count : counts) {
        CAPTURE(act_name(act));
        CAPTURE(count);
        const std::size_t n = static_cast<std::size_t>(count);
        std::vector<float> y(n), dy(n + 4);
        fill(rng, y);
        fill(rng, dy, -3.0f, 3.0f);
        if (n > 2) y[1] = 0.0f, y[2] = -0.0f;  // relu's boundary
        std::vector<float> want(n + 4, kSentinel);
        ref_table().act_backward(act, n, y.data(), dy.data(), want.data());
        for (std::size_t i = n; i < want.size(); ++i) CHECK(want[i] == kSentinel);
        for (const KernelTable* t : simd) {
          CAPTURE(csro::kernels::name(t->variant));
          std::vector<float> got(n + 4, kSentinel);
          t->act_backward(act, n, y.data(), dy.data(), got.data());
          CHECK(same_bits(got, want));
          std::vector<float> inplace = dy;
          for (std::size_t i = n; i < inplace.size(); ++i) inplace[i] = kSentinel;
          t->act_backward(act, n, y.data(), inplace.data(), inplace.data());
          CHECK(same_bits(inplace, want));
        }
      }
  }

  TEST_CASE("adam variants equal ref bitwise over several steps and match textbook Adam") {
    const auto simd = simd_tables();
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    Rng rng(seed, "test_dense_adam", 0);
    std::vector<int> counts = kAwkward;
    counts.push_back(1000);
    // the float hyper-parameters, widened, so the reference differs only in the arithmetic
    const double lr = 3e-4, beta1 = static_cast<double>(0.9f), beta2 = static_cast<double>(0.999f),
                 eps = static_cast<double>(1e-8f);
    for (int count : counts) {
      CAPTURE(count);
      const std::size_t n = static_cast<std::size_t>(count);
      std::vector<float> p0(n + 4, kSentinel);
      for (std::size_t i = 0; i < n; ++i) p0[i] = rng.uniform(-1, 1);
      std::vector<std::vector<float>> grads(6, std::vector<float>(n));
      for (auto& g : grads) fill(rng, g, -2.0f, 2.0f);

      auto run = [&](const KernelTable& t, std::vector<float>& p, std::vector<float>& m,
                     std::vector<float>& v) {
        p = p0;
        m.assign(n + 4, 0.0f);
        v.assign(n + 4, 0.0f);
        for (std::size_t step = 1; step <= grads.size(); ++step) {
          AdamArgs args;
          args.beta1 = static_cast<float>(beta1);
          args.beta2 = static_cast<float>(beta2);
          args.eps = static_cast<float>(eps);
          const double s = static_cast<double>(step);
          args.step_size = static_cast<float>(lr / (1.0 - std::pow(beta1, s)));
          args.sqrt_bc2 = static_cast<float>(std::sqrt(1.0 - std::pow(beta2, s)));
          t.adam(n, p.data(), grads[step - 1].data(), m.data(), v.data(), args);
        }
      };
      std::vector<float> p, m, v;
      run(ref_table(), p, m, v);
      for (std::size_t i = n; i < p.size(); ++i) {
        CHECK(p[i] == kSentinel);
        CHECK(m[i] == 0.0f);
        CHECK(v[i] == 0.0f);
      }

      // textbook Adam (Kingma and Ba, PyTorch's form) in double precision
      for (std::size_t i = 0; i < n; ++i) {
        double pd = p0[i], md = 0.0, vd = 0.0;
        for (std::size_t step = 1; step <= grads.size(); ++step) {
          const double g = grads[step - 1][i], s = static_cast<double>(step);
          md = beta1 * md + (1.0 - beta1) * g;
          vd = beta2 * vd + (1.0 - beta2) * g * g;
          const double denom = std::sqrt(vd) / std::sqrt(1.0 - std::pow(beta2, s)) + eps;
          pd -= lr / (1.0 - std::pow(beta1, s)) * md / denom;
        }
        CAPTURE(i);
        CHECK(std::fabs(p[i] - pd) <= 1e-6);
        CHECK(std::fabs(m[i] - md) <= 1e-5 * std::fabs(md) + 1e-7);
        CHECK(std::fabs(v[i] - vd) <= 1e-5 * std::fabs(vd) + 1e-9);
      }
      for (const KernelTable* t : simd) {
        CAPTURE(csro::kernels::name(t->variant));
        std::vector<float> ps, ms, vs;
        run(*t, ps, ms, vs);
        CHECK(same_bits(ps, p));
        CHECK(same_bits(ms, m));
        CHECK(same_bits(vs, v));
      }
    }
  }
}

TEST_SUITE("unit") {
  TEST_CASE("gemm ref computes act of init plus A times B") {
    // C = act(init + A B) against double-precision sums; each float chain is within a few ulp
    const std::uint64_t seed = test_seed();
    CAPTURE(seed);
    Rng rng(seed, "test_dense_gemm_double", 0);
    for (Act act : kActs)
      for (Init init : kInits)
        for (Form form : kForms) {
          CAPTURE(act_name(act));
          const GemmCase gc(rng, 9, 21, 33, act, init, form);
          const std::vector<float> c = gc.run(ref_table());
          double worst = 0.0;
          for (int i = 0; i < gc.m; ++i)
            for (int j = 0; j < gc.n; ++j) {
              double acc = init == Init::bias ? gc.bias[static_cast<std::size_t>(j)]
                           : init == Init::accumulate
                               ? gc.c0[static_cast<std::size_t>(i * gc.ldc + j)]
                               : 0.0;
              for (int p = 0; p < gc.k; ++p)
                acc += static_cast<double>(gc.a_at(i, p)) *
                       gc.b[static_cast<std::size_t>(p * gc.ldb + j)];
              if (act == Act::relu) acc = acc > 0.0 ? acc : 0.0;
              if (act == Act::tanh) acc = std::tanh(acc);
              const double err = std::fabs(c[static_cast<std::size_t>(i * gc.ldc + j)] - acc);
              worst = err > worst ? err : worst;
            }
          CHECK(worst <= 2e-5);
        }
  }

  TEST_CASE("gemm with K of 0 gives act of init and M or N of 0 writes nothing") {
    std::vector<const KernelTable*> all = simd_tables();
    all.push_back(&ref_table());
    const float nan = std::numeric_limits<float>::quiet_NaN();
    // relu's edge values: -0 and NaN both become +0, as x > 0 ? x : 0 says
    const std::vector<float> bias = {-0.0f, nan, 2.5f, -1.0f, 0.0f, 3.0f, -7.0f, 1e-30f, -1e-30f};
    const int n = static_cast<int>(bias.size());
    for (const KernelTable* t : all) {
      CAPTURE(csro::kernels::name(t->variant));
      std::vector<float> c(static_cast<std::size_t>(2 * n), kSentinel);
      GemmArgs g;
      g.m = 2;
      g.n = n;
      g.k = 0;
      g.c = c.data();
      g.ldc = n;
      g.bias = bias.data();
      g.act = Act::relu;
      t->gemm(g);
      for (int r = 0; r < 2; ++r)
        for (int j = 0; j < n; ++j) {
          const float x = bias[static_cast<std::size_t>(j)];
          const float want = x > 0.0f ? x : 0.0f;
          CHECK(std::memcmp(&c[static_cast<std::size_t>(r * n + j)], &want, sizeof want) == 0);
        }
      g.bias = nullptr;
      g.act = Act::identity;
      t->gemm(g);  // zero init gives +0 everywhere
      const float plus_zero = 0.0f;
      for (float x : c) CHECK(std::memcmp(&x, &plus_zero, sizeof x) == 0);
      std::vector<float> untouched(8, kSentinel);
      g.c = untouched.data();
      g.m = 0;
      g.n = 4;
      t->gemm(g);
      g.m = 2;
      g.n = 0;
      t->gemm(g);
      for (float x : untouched) CHECK(x == kSentinel);
    }
  }

  TEST_CASE("colsum chains rows in order and act_backward follows its formulas") {
    const KernelTable& r = ref_table();
    const float x[] = {1.0f, 2.0f, 1e8f, -3.0f, -1e8f, 0.5f, 4.0f, 0.25f};  // 4 rows x 2
    float out[2] = {1.0f, 10.0f};
    r.colsum(4, 2, x, 2, out, true);
    // column 0: ((1 + 1) + 1e8) - 1e8 + 4 = 4 in float (the 2 is absorbed by 1e8)
    CHECK(out[0] == ((1.0f + 1.0f + 1e8f) + -1e8f) + 4.0f);
    CHECK(out[1] == 10.0f + 2.0f - 3.0f + 0.5f + 0.25f);
    r.colsum(4, 2, x, 2, out, false);
    CHECK(out[1] == 2.0f - 3.0f + 0.5f + 0.25f);

    const float y[] = {0.5f, -0.5f, 0.0f, 0.9f};
    const float dy[] = {2.0f, 3.0f, 4.0f, -1.0f};
    float dz[4];
    r.act_backward(Act::relu, 4, y, dy, dz);
    CHECK(dz[0] == 2.0f);
    CHECK(dz[1] == 0.0f);
    CHECK(dz[2] == 0.0f);
    CHECK(dz[3] == -1.0f);
    r.act_backward(Act::tanh, 4, y, dy, dz);
    CHECK(dz[0] == 2.0f * 0.75f);
    CHECK(dz[3] == doctest::Approx(-(1.0 - 0.81)).epsilon(1e-6));
    r.act_backward(Act::identity, 4, y, dy, dz);
    CHECK(std::memcmp(dz, dy, sizeof dz) == 0);
  }

  TEST_CASE("select switches the active table and refuses unavailable variants") {
    const Variant before = csro::kernels::active().variant;
    for (Variant v : {Variant::ref, Variant::avx2, Variant::avx512}) {
      CAPTURE(csro::kernels::name(v));
      if (csro::kernels::available(v)) {
        CHECK(csro::kernels::select(v));
        CHECK(csro::kernels::active().variant == v);
        REQUIRE(csro::kernels::table(v) != nullptr);
        CHECK(csro::kernels::table(v)->variant == v);
        CHECK(&csro::kernels::active() == csro::kernels::table(v));
      } else {
        MESSAGE("kernel variant " << csro::kernels::name(v) << " not available: checking refusal");
        const Variant now = csro::kernels::active().variant;
        CHECK_FALSE(csro::kernels::select(v));
        CHECK(csro::kernels::active().variant == now);
        CHECK(csro::kernels::table(v) == nullptr);
      }
    }
    CHECK(csro::kernels::available(Variant::ref));
    CHECK(csro::kernels::select(before));
    CHECK(csro::kernels::active().variant == before);
  }
}

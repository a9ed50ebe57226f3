// Every kernel of kernels.hpp, per compiled variant the CPU runs, on the shapes the nets use.
// GFLOP/s where the flop count is defined (gemm 2mnk, Adam 13 per element, colsum and
// act_backward 1), with % of the same ISA's 1-thread FMA peak; element rate for the rest.
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "engine/core/rng.hpp"
#include "perf/bench.hpp"

namespace csro::perf {
namespace {

using kernels::Act;
using kernels::KernelTable;
using kernels::Variant;

struct Buffers {
  std::vector<float> a, b, c, d, e, f, g;
  std::vector<std::int32_t> ids;
};

std::vector<float> random_vec(std::size_t n, float lo, float hi, std::uint64_t index) {
  Rng rng(7, "perf.kernels", index);
  std::vector<float> v(n);
  for (float& x : v) x = rng.uniform(lo, hi);
  return v;
}

struct Case {
  std::string name;    // without the variant
  double flops = 0.0;  // 0 = not defined for this kernel
  double elems = 0.0;  // for the element rate
  std::function<void(const KernelTable&)> run;
};

std::vector<Case> make_cases(Buffers& buf) {
  std::vector<Case> cases;
  constexpr std::size_t kBig = 4096 * 256;
  buf.a = random_vec(kBig, -1.0f, 1.0f, 1);
  buf.b = random_vec(kBig, -1.0f, 1.0f, 2);
  buf.c = random_vec(kBig, -1.0f, 1.0f, 3);
  buf.d = random_vec(kBig, 0.1f, 2.0f, 4);  // positive (log input, variances, Adam v)
  buf.e = random_vec(kBig, -1.0f, 1.0f, 5);
  buf.f = random_vec(kBig, -1.0f, 1.0f, 6);
  buf.g = random_vec(kBig, -1.0f, 1.0f, 7);
  buf.ids.resize(256);
  for (std::size_t i = 0; i < buf.ids.size(); ++i) buf.ids[i] = static_cast<std::int32_t>(i % 16);
  float* A = buf.a.data();
  float* B = buf.b.data();
  float* C = buf.c.data();
  float* D = buf.d.data();
  float* E = buf.e.data();
  float* F = buf.f.data();
  float* G = buf.g.data();
  const std::int32_t* ids = buf.ids.data();

  // forward: C = act(X W + b), X m x k, W k x n
  auto fwd = [&](int m, int k, int n, Act act) {
    Case c;
    c.name = "gemm_fwd_m" + std::to_string(m) + "_k" + std::to_string(k) + "_n" + std::to_string(n);
    c.flops = 2.0 * m * n * k;
    c.elems = static_cast<double>(m) * n;
    c.run = [=](const KernelTable& t) {
      kernels::GemmArgs g;
      g.m = m, g.n = n, g.k = k;
      g.a = A, g.a_row_stride = k, g.a_col_stride = 1;
      g.b = B, g.ldb = n;
      g.c = C, g.ldc = n;
      g.bias = E;
      g.act = act;
      t.gemm(g);
    };
    cases.push_back(std::move(c));
  };
  // weight gradient: dW (in x out) += X^T dZ, X rows x in, dZ rows x out: A = X^T by strides
  auto bwdw = [&](int rows, int in, int out) {
    Case c;
    c.name = "gemm_bwdw_m" + std::to_string(in) + "_k" + std::to_string(rows) + "_n" +
             std::to_string(out);
    c.flops = 2.0 * rows * in * out;
    c.elems = static_cast<double>(in) * out;
    c.run = [=](const KernelTable& t) {
      kernels::GemmArgs g;
      g.m = in, g.n = out, g.k = rows;
      g.a = A, g.a_row_stride = 1, g.a_col_stride = in;
      g.b = B, g.ldb = out;
      g.c = C, g.ldc = out;
      g.accumulate = true;
      t.gemm(g);
    };
    cases.push_back(std::move(c));
  };
  // backward-data: dX (rows x in) = dZ W^T, with W^T stored out x in
  auto bwdd = [&](int rows, int in, int out) {
    Case c;
    c.name = "gemm_bwdd_m" + std::to_string(rows) + "_k" + std::to_string(out) + "_n" +
             std::to_string(in);
    c.flops = 2.0 * rows * in * out;
    c.elems = static_cast<double>(rows) * in;
    c.run = [=](const KernelTable& t) {
      kernels::GemmArgs g;
      g.m = rows, g.n = in, g.k = out;
      g.a = A, g.a_row_stride = out, g.a_col_stride = 1;
      g.b = B, g.ldb = in;
      g.c = C, g.ldc = in;
      t.gemm(g);
    };
    cases.push_back(std::move(c));
  };
  fwd(256, 256, 256, Act::relu);
  fwd(4096, 256, 256, Act::relu);
  fwd(256, 46, 256, Act::relu);
  fwd(256, 256, 1, Act::identity);
  fwd(1, 256, 256, Act::relu);
  // the same 256 KiB of weights as one strip and as two: a 1-row product narrower than a row of B
  // reads B in strips, one row apart (the batch-1 forward's cost on AVX2, perf/README.md)
  fwd(1, 1024, 64, Act::relu);
  fwd(1, 512, 128, Act::relu);
  bwdw(256, 256, 256);
  bwdw(4096, 256, 256);
  bwdd(256, 256, 256);
  bwdd(4096, 256, 256);

  auto elementwise = [&](const std::string& name, std::size_t n, double flops_per,
                         std::function<void(const KernelTable&, std::size_t)> fn) {
    Case c;
    c.name = name + "_n" + std::to_string(n);
    c.flops = flops_per * static_cast<double>(n);
    c.elems = static_cast<double>(n);
    c.run = [fn, n](const KernelTable& t) { fn(t, n); };
    cases.push_back(std::move(c));
  };
  {
    Case c;
    c.name = "colsum_m4096_n256";
    c.flops = 4096.0 * 256;
    c.elems = 4096.0 * 256;
    c.run = [=](const KernelTable& t) { t.colsum(4096, 256, A, 256, C, false); };
    cases.push_back(std::move(c));
  }
  elementwise("act_backward_relu", 4096 * 256, 1.0,
              [=](const KernelTable& t, std::size_t n) { t.act_backward(Act::relu, n, A, B, C); });
  elementwise("act_backward_tanh", 65536, 3.0,
              [=](const KernelTable& t, std::size_t n) { t.act_backward(Act::tanh, n, A, B, C); });
  // the whole Q net's parameter count (46*256 + 2*256*256 + 256 + biases)
  elementwise("adam", 143'617, 13.0, [=](const KernelTable& t, std::size_t n) {
    kernels::AdamArgs args;
    args.step_size = 3e-4f;
    args.sqrt_bc2 = 0.5f;
    t.adam(n, C, A, E, D, args);  // params drift; the moments stay finite and positive
  });
  elementwise("exp", 65536, 0.0, [=](const KernelTable& t, std::size_t n) { t.exp(n, A, C); });
  elementwise("log", 65536, 0.0, [=](const KernelTable& t, std::size_t n) { t.log(n, D, C); });
  elementwise("tanh", 65536, 0.0, [=](const KernelTable& t, std::size_t n) { t.tanh(n, A, C); });
  elementwise("softplus", 65536, 0.0,
              [=](const KernelTable& t, std::size_t n) { t.softplus(n, A, C); });
  elementwise("log_sigmoid", 65536, 0.0,
              [=](const KernelTable& t, std::size_t n) { t.log_sigmoid(n, A, C); });
  elementwise("sigmoid", 65536, 0.0,
              [=](const KernelTable& t, std::size_t n) { t.sigmoid(n, A, C); });
  {
    // SAC's policy head on a batch of 256, action dim 6
    Case c;
    c.name = "tanh_gaussian_forward_r256_d6";
    c.elems = 256.0 * 6;
    c.run = [=](const KernelTable& t) {
      t.tanh_gaussian_forward(256, 6, A, G, B, C, F, G + 131072);
    };
    cases.push_back(std::move(c));
    Case b;
    b.name = "tanh_gaussian_backward_r256_d6";
    b.elems = 256.0 * 6;
    b.run = [=](const KernelTable& t) {
      t.tanh_gaussian_backward(256, 6, G, B, F, A, E, C, G + 65536);
    };
    cases.push_back(std::move(b));
  }
  elementwise("gaussian_nll_forward", 65536, 0.0,
              [=](const KernelTable& t, std::size_t n) { t.gaussian_nll_forward(n, A, B, D, C); });
  elementwise("gaussian_nll_backward", 65536, 0.0, [=](const KernelTable& t, std::size_t n) {
    t.gaussian_nll_backward(n, A, B, D, nullptr, C, F);
  });
  {
    Case c;
    c.name = "club_terms_n256_d20";
    c.elems = 256.0 * 20;
    c.run = [=](const KernelTable& t) {
      float pos = 0.0f, neg = 0.0f;
      t.club_terms(256, 20, A, B, D, 1.0f, &pos, &neg, C);
      keep(&pos);
      keep(&neg);
    };
    cases.push_back(std::move(c));
    Case f;
    f.name = "focal_loss_t256_d20";
    f.elems = 256.0 * 255 / 2;  // pairs
    f.run = [=](const KernelTable& t) {
      float loss = t.focal_loss(256, 20, A, ids, 1.0f, C);
      keep(&loss);
    };
    cases.push_back(std::move(f));
  }
  return cases;
}

}  // namespace

void bench_kernels(Context& ctx) {
  Buffers buf;
  std::vector<Case> cases = make_cases(buf);
  for (Variant v : {Variant::ref, Variant::avx2, Variant::avx512}) {
    const KernelTable* t = kernels::table(v);
    if (!t) continue;
    const std::string vname(kernels::name(v));
    for (const Case& c : cases) {
      // the scalar reference takes seconds per call on the 4096-row shapes: small shapes only
      if (v == Variant::ref && c.flops > 1e8) continue;
      const std::string key = "kern_" + vname + "_" + c.name;
      if (!selected(ctx.opt, key)) continue;
      const KernelTable& table = *t;
      const Timing tm = measure(ctx.opt, [&] {
        c.run(table);
        keep(buf.c.data());
      });
      ctx.figures.set(key + "_us", tm.median_us);
      std::string gflops = "-";
      if (c.flops > 0.0) {
        const double g = c.flops / (tm.median_us * 1e3);
        ctx.figures.set(key + "_gflops", g);
        gflops = fmt_num(g, 2);
      }
      const double melems = c.elems / tm.median_us;
      const std::size_t row = ctx.kernel_table.row(
          {c.name, vname, fmt_num(tm.median_us, 2), gflops, "-", fmt_num(melems, 1)});
      if (c.flops > 0.0)
        ctx.pending_pct.push_back({key + "_gflops", v, 1, &ctx.kernel_table, row, 4});
    }
  }
}

}  // namespace csro::perf

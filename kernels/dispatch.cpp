// Builds one KernelTable per compiled variant from the parts its TUs export as constant data, and
// chooses the active one. This TU has no ISA flags: it only copies function addresses, so building
// every table on any CPU is safe; a variant's code first runs once the CPU check has passed.
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <mutex>

#include "kernels/detail/parts.hpp"
#include "kernels/kernels.hpp"

namespace csro::kernels {
namespace {

bool cpu_supports(Variant v) {
  switch (v) {
    case Variant::ref:
      return true;
    case Variant::avx2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case Variant::avx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw");
  }
  return false;
}

bool table_complete(const KernelTable& t) {
  return t.gemm && t.colsum && t.act_backward && t.adam && t.exp && t.log && t.tanh && t.softplus &&
         t.log_sigmoid && t.sigmoid && t.tanh_gaussian_forward && t.tanh_gaussian_backward &&
         t.gaussian_nll_forward && t.gaussian_nll_backward && t.club_terms && t.focal_loss;
}

struct Tables {
  KernelTable by_variant[kVariantCount]{};
  bool compiled[kVariantCount]{};

  Tables() {
    auto build = [&](Variant v, const DenseKernels& dense, const MathKernels& math) {
      KernelTable& t = by_variant[static_cast<int>(v)];
      t = KernelTable{dense, math, v};
      if (!table_complete(t)) {
        std::fprintf(stderr, "csro: internal error: kernel table '%s' has missing entries\n",
                     name(v).data());
        std::abort();
      }
      compiled[static_cast<int>(v)] = true;
    };
    build(Variant::ref, detail::dense_ref, detail::math_ref);
#if defined(CSRO_HAVE_AVX2)
    build(Variant::avx2, detail::dense_avx2, detail::math_avx2);
#endif
#if defined(CSRO_HAVE_AVX512)
    build(Variant::avx512, detail::dense_avx512, detail::math_avx512);
#endif
  }
};

const Tables& tables() {
  static const Tables t;
  return t;
}

std::atomic<const KernelTable*> g_active{nullptr};
std::once_flag g_init;

void init_active() {
  Variant chosen = Variant::ref;
  if (const char* env = std::getenv("CSRO_KERNELS"); env && *env) {
    if (!parse_variant(env, chosen)) {
      std::fprintf(stderr,
                   "csro: CSRO_KERNELS='%s' is not a kernel variant (expected ref|avx2|avx512)\n",
                   env);
      std::exit(2);
    }
    if (!available(chosen)) {
      std::fprintf(stderr, "csro: CSRO_KERNELS=%s is not available here (%s)\n", env,
                   tables().compiled[static_cast<int>(chosen)] ? "this CPU lacks it"
                                                               : "not compiled into this build");
      std::exit(2);
    }
  } else {
    for (Variant v : {Variant::avx512, Variant::avx2}) {
      if (available(v)) {
        chosen = v;
        break;
      }
    }
  }
  g_active.store(&tables().by_variant[static_cast<int>(chosen)]);
}

}  // namespace

std::string_view name(Variant v) {
  switch (v) {
    case Variant::ref:
      return "ref";
    case Variant::avx2:
      return "avx2";
    case Variant::avx512:
      return "avx512";
  }
  return "?";
}

bool parse_variant(std::string_view text, Variant& out) {
  for (Variant v : {Variant::ref, Variant::avx2, Variant::avx512}) {
    if (text == name(v)) {
      out = v;
      return true;
    }
  }
  return false;
}

bool available(Variant v) {
  return tables().compiled[static_cast<int>(v)] && cpu_supports(v);
}

const KernelTable* table(Variant v) {
  return available(v) ? &tables().by_variant[static_cast<int>(v)] : nullptr;
}

const KernelTable& active() {
  std::call_once(g_init, init_active);
  return *g_active.load(std::memory_order_relaxed);
}

bool select(Variant v) {
  std::call_once(g_init, init_active);
  if (!available(v)) return false;
  g_active.store(&tables().by_variant[static_cast<int>(v)]);
  return true;
}

void transpose(int rows, int cols, const float* src, std::ptrdiff_t lds, float* dst,
               std::ptrdiff_t ldd) {
  // blocked so both sides stay in cache for the 256x256 weights
  constexpr int kBlock = 32;
  for (int i0 = 0; i0 < rows; i0 += kBlock) {
    for (int j0 = 0; j0 < cols; j0 += kBlock) {
      const int i1 = i0 + kBlock < rows ? i0 + kBlock : rows;
      const int j1 = j0 + kBlock < cols ? j0 + kBlock : cols;
      for (int i = i0; i < i1; ++i)
        for (int j = j0; j < j1; ++j) dst[j * ldd + i] = src[i * lds + j];
    }
  }
}

}  // namespace csro::kernels

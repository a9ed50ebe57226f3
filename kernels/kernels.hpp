// csro kernels: pure functions on raw float spans. No state, no allocation, no exceptions.
//
// Every kernel exists as a scalar reference (kernels/ref/, plain loops with std::fma) and, where
// compiled, as AVX2+FMA and AVX-512 variants (kernels/x86/). All variants are collected into one
// KernelTable each; dispatch.cpp picks the active table once at start-up from CPUID, unless
// CSRO_KERNELS=ref|avx2|avx512 (or `csro --kernels`) asks for a specific one.
//
// Bit-identity contract (see kernels/README.md): each output element is produced by the same
// sequence of IEEE operations in every variant. SIMD code vectorises *across outputs* (every lane
// runs the reference's sequential chain for its own output), never across one reduction, and
// the transcendentals share one polynomial form (kernels/math.hpp) instantiated per ISA. Tests
// demand bitwise equality between variants; a kernel that cannot keep it documents its bound
// next to its declaration below.
//
// Layout conventions: matrices are row-major with an explicit leading dimension (elements, not
// bytes). "rows" is the batch axis; "cols"/"n" is the feature axis.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace csro::kernels {

enum class Variant : std::uint8_t { ref = 0, avx2 = 1, avx512 = 2 };
inline constexpr int kVariantCount = 3;

enum class Act : std::uint8_t { identity = 0, relu = 1, tanh = 2 };

// One block of C = act(init + A * B), M x N, inner dimension K.
//   A[i,p] = a[i * a_row_stride + p * a_col_stride]  (two strides: A = X for the forward pass,
//                                                      A = X^T for weight gradients)
//   B[p,j] = b[p * ldb + j]                           (contiguous along j: the vectorised axis)
//   C[i,j] = c[i * ldc + j]
// Each C[i,j] is one chain: acc = init; for p = 0..K-1: acc = fma(A[i,p], B[p,j], acc);
// C[i,j] = act(acc), with init = bias[j] if bias, C[i,j] if accumulate, else 0.
// bias and accumulate are mutually exclusive. K = 0 gives act(init). M or N = 0 is a no-op.
struct GemmArgs {
  int m = 0, n = 0, k = 0;
  const float* a = nullptr;
  std::ptrdiff_t a_row_stride = 0, a_col_stride = 1;
  const float* b = nullptr;
  std::ptrdiff_t ldb = 0;
  float* c = nullptr;
  std::ptrdiff_t ldc = 0;
  const float* bias = nullptr;
  bool accumulate = false;
  Act act = Act::identity;
};

// Adam with PyTorch semantics (torch.optim.Adam, no weight decay, no amsgrad). The caller folds
// the bias corrections in double precision and passes them rounded to float:
//   step_size = lr / (1 - beta1^t),  sqrt_bc2 = sqrt(1 - beta2^t).
// Per element, in this order (no contraction):
//   m = beta1*m + (1-beta1)*g;  v = beta2*v + ((1-beta2)*g)*g;
//   p = p - step_size * (m / (sqrt(v) / sqrt_bc2 + eps))
struct AdamArgs {
  float beta1 = 0.9f, beta2 = 0.999f, eps = 1e-8f;
  float step_size = 0.0f, sqrt_bc2 = 1.0f;
};

// The function-pointer table of one variant, in the two parts its TUs export (dense layers and
// the optimizer; elementwise math and losses). Every pointer is non-null in every table.
struct DenseKernels {
  void (*gemm)(const GemmArgs& args);
  // out[j] = one chain acc = (accumulate ? out[j] : 0); for r = 0..rows-1: acc += x[r*ldx + j]
  // (so splitting the rows over two accumulate calls is exact). The bias gradient of a dense layer.
  void (*colsum)(int rows, int n, const float* x, std::ptrdiff_t ldx, float* out, bool accumulate);
  // dz[i] = dy[i] * act'(y[i]) given the activation's *output* y: relu: y > 0 ? dy : 0;
  // tanh: dy * fma(-y, y, 1); identity: dy. In-place (dz == dy) allowed.
  void (*act_backward)(Act act, std::size_t count, const float* y, const float* dy, float* dz);
  // Adam step over count parameters (see AdamArgs).
  void (*adam)(std::size_t count, float* param, const float* grad, float* m, float* v,
               const AdamArgs& args);
};

struct MathKernels {
  // ---- elementwise transcendentals (in-place allowed; finite for every finite input) ------------
  void (*exp)(std::size_t count, const float* x, float* y);  // input clamped to [-87.3, 88.7]
  void (*log)(std::size_t count, const float* x, float* y);  // input clamped to >= FLT_MIN
  void (*tanh)(std::size_t count, const float* x, float* y);
  void (*softplus)(std::size_t count, const float* x, float* y);     // max(x,0) + log1p(exp(-|x|))
  void (*log_sigmoid)(std::size_t count, const float* x, float* y);  // -softplus(-x)
  void (*sigmoid)(std::size_t count, const float* x, float* y);      // softplus'(x)

  // ---- tanh-Gaussian policy head (rows x dim, contiguous) ---------------------------------------
  // u = mean + exp(log_std) * eps;  a = tanh(u);
  // logp[r] = sum_d [ -eps^2/2 - log_std - log(2 pi)/2 - log(1 - a^2 + 1e-6) ]  (rlkit TanhNormal)
  // log_std must already be clamped by the caller.
  void (*tanh_gaussian_forward)(int rows, int dim, const float* mean, const float* log_std,
                                const float* eps, float* u, float* a, float* logp);
  // Reparameterised backward with eps held fixed: given dL/da (rows x dim, may be null = 0) and
  // dL/dlogp (rows, may be null = 0), writes dL/dmean and dL/dlog_std (rows x dim).
  void (*tanh_gaussian_backward)(int rows, int dim, const float* log_std, const float* eps,
                                 const float* a, const float* grad_a, const float* grad_logp,
                                 float* grad_mean, float* grad_log_std);

  // ---- CLUB / variational net (L_VD and L_minMI), count elements
  // ----------------------------------- nll[i] = (e - mu)^2 / (2 var) + log(var) / 2     (Gaussian
  // NLL without its constant)
  void (*gaussian_nll_forward)(std::size_t count, const float* e, const float* mu, const float* var,
                               float* nll);
  // d nll / d mu and d nll / d var, each times grad[i] (grad may be null = 1).
  void (*gaussian_nll_backward)(std::size_t count, const float* e, const float* mu,
                                const float* var, const float* grad, float* grad_mu,
                                float* grad_var);
  // CLUB terms for one task in closed form, e/mu/var are n x dim (row j = context transition j):
  //   pos = mean_{j,d} (e_jd - mu_jd)^2 / var_jd
  //   neg = mean_{i,d} (E2_d - 2 mu_id E1_d + mu_id^2) / var_id,  E1_d = mean_j e_jd,
  //         E2_d = mean_j e_jd^2   (= mean over all n^2 pairs (i,j) of (e_jd - mu_id)^2 / var_id)
  // Writes *pos, *neg and, if grad_e is non-null, d(neg - pos)/d e (n x dim) scaled by `scale`.
  void (*club_terms)(int n, int dim, const float* e, const float* mu, const float* var, float scale,
                     float* pos, float* neg, float* grad_e);

  // ---- FOCAL distance-metric loss (L_maxMI without its weight) ----------------------------------
  // z is t x dim, task_ids has t entries. m_pq = mean_d (z_pd - z_qd)^2 over pairs p < q;
  // loss = POS/(n_pos + 1e-3) + NEG/(n_neg + 1e-3), POS = sum sqrt(m + 1e-3) over same-id pairs,
  // NEG = sum 1/(m + 0.1) over different-id pairs (CSRO sac.py FOCAL_z_loss). Returns the loss;
  // writes d loss / d z (t x dim) scaled by `scale` when grad_z is non-null.
  float (*focal_loss)(int t, int dim, const float* z, const std::int32_t* task_ids, float scale,
                      float* grad_z);
};

struct KernelTable : DenseKernels, MathKernels {
  Variant variant;
};

// ---- dispatch ---------------------------------------------------------------------------------
// The table in use. Chosen on first use: CSRO_KERNELS if set (a variant the CPU or build lacks is
// a fatal error naming it), otherwise the best variant this CPU and build support.
const KernelTable& active();
// Switch the active table (tests, `csro --kernels`). Returns false, changing nothing, when the
// variant is not compiled in or the CPU cannot run it.
bool select(Variant v);
// The table of a given variant, or nullptr when it is not available here.
const KernelTable* table(Variant v);
// Compiled into this build *and* supported by this CPU.
bool available(Variant v);
std::string_view name(Variant v);
// Parses "ref" | "avx2" | "avx512"; false on anything else.
bool parse_variant(std::string_view text, Variant& out);

// Convenience forwarding to the active table.
inline void gemm(const GemmArgs& args) {
  active().gemm(args);
}

// Plain copy-transpose dst[j*ldd + i] = src[i*lds + j] (rows x cols -> cols x rows). No arithmetic,
// so one implementation serves every variant.
void transpose(int rows, int cols, const float* src, std::ptrdiff_t lds, float* dst,
               std::ptrdiff_t ldd);

}  // namespace csro::kernels

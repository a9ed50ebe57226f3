// The SIMD vocabulary of csro_kernels: one small struct of inline wrappers per ISA.
//
//   VecF1   scalar float, W = 1            (always)
//   VecF8   __m256, W = 8                  (only when compiled with __AVX2__ and __FMA__)
//   VecF16  __m512, W = 16                 (only when compiled with __AVX512F__)
//
// Each float vector type V carries V::W, V::I (its int32 vector) and V::M (its comparison mask).
// Constructors are static members (V::loadu(p), V::set1(x), ...); arithmetic is free functions and
// operators found by ADL, so one template (kernels/math.hpp, kernels/dense.hpp) serves every ISA.
//
// Every op is the exact IEEE-754 single-precision equivalent of its scalar form under the default
// rounding mode: + - * / sqrt are correctly rounded, fma(a, b, c) = a*b + c rounded once, and
// min/max/select follow the x86 operand rules (min(a, b) = a < b ? a : b, so a NaN in either
// operand yields b). A template written against this vocabulary therefore gives identical bits
// for W = 1, 8 and 16; that is the whole point of the file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__AVX2__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

// Each ISA's copy lives in its own inline namespace: the ref TU and the AVX TUs are compiled with
// different -m flags, and without this an inline VecF1 op (or a template instantiated on it) from
// an AVX TU could be picked by the linker for the ref TU, breaking ref on CPUs without AVX. For
// the same reason the scalar ops use __builtin_fmaf & co. rather than the inline std:: wrappers.
#if defined(__AVX512F__)
#define CSRO_SIMD_ABI abi_avx512
#elif defined(__AVX2__) && defined(__FMA__)
#define CSRO_SIMD_ABI abi_avx2
#else
#define CSRO_SIMD_ABI abi_base
#endif

namespace csro::kernels::simd {
inline namespace CSRO_SIMD_ABI {

// ---- scalar (W = 1) -----------------------------------------------------------------------------
struct VecI1 {
  std::int32_t v;
  static VecI1 set1(std::int32_t x) noexcept { return {x}; }
};
struct MaskF1 {
  bool m;
};
struct VecF1 {
  static constexpr int W = 1;
  using I = VecI1;
  using M = MaskF1;
  float v;

  static VecF1 set1(float x) noexcept { return {x}; }
  static VecF1 zero() noexcept { return {0.0f}; }
  static VecF1 load(const float* p) noexcept { return {*p}; }
  static VecF1 loadu(const float* p) noexcept { return {*p}; }
  // first n lanes from p (n < W), the rest zero
  static VecF1 loadu_partial(const float* p, std::size_t n) noexcept { return {n ? *p : 0.0f}; }
  void store(float* p) const noexcept { *p = v; }
  void storeu(float* p) const noexcept { *p = v; }
  void storeu_partial(float* p, std::size_t n) const noexcept {
    if (n) *p = v;
  }
  // lanes < n (n in 0..W), for a tail mask computed once and used by many loads and stores
  static MaskF1 first(int n) noexcept { return {n > 0}; }
  // masked-off lanes are never read or written (and read back as zero)
  static VecF1 loadu_masked(const float* p, MaskF1 m) noexcept { return {m.m ? *p : 0.0f}; }
  void storeu_masked(float* p, MaskF1 m) const noexcept {
    if (m.m) *p = v;
  }
};

inline VecF1 operator+(VecF1 a, VecF1 b) noexcept {
  return {a.v + b.v};
}
inline VecF1 operator-(VecF1 a, VecF1 b) noexcept {
  return {a.v - b.v};
}
inline VecF1 operator*(VecF1 a, VecF1 b) noexcept {
  return {a.v * b.v};
}
inline VecF1 operator/(VecF1 a, VecF1 b) noexcept {
  return {a.v / b.v};
}
inline VecF1 operator-(VecF1 a) noexcept {
  return {-a.v};
}
inline VecF1 fma(VecF1 a, VecF1 b, VecF1 c) noexcept {
  return {__builtin_fmaf(a.v, b.v, c.v)};
}
// c - a*b, rounded once
inline VecF1 fnma(VecF1 a, VecF1 b, VecF1 c) noexcept {
  return {__builtin_fmaf(-a.v, b.v, c.v)};
}
inline VecF1 min(VecF1 a, VecF1 b) noexcept {
  return {a.v < b.v ? a.v : b.v};
}
inline VecF1 max(VecF1 a, VecF1 b) noexcept {
  return {a.v > b.v ? a.v : b.v};
}
inline VecF1 sqrt(VecF1 a) noexcept {
  return {__builtin_sqrtf(a.v)};
}
inline VecF1 abs(VecF1 a) noexcept {
  return {__builtin_fabsf(a.v)};
}
inline MaskF1 lt(VecF1 a, VecF1 b) noexcept {
  return {a.v < b.v};
}
inline MaskF1 le(VecF1 a, VecF1 b) noexcept {
  return {a.v <= b.v};
}
inline MaskF1 gt(VecF1 a, VecF1 b) noexcept {
  return {a.v > b.v};
}
inline MaskF1 ge(VecF1 a, VecF1 b) noexcept {
  return {a.v >= b.v};
}
inline MaskF1 eq(VecF1 a, VecF1 b) noexcept {
  return {a.v == b.v};
}
inline MaskF1 mask_and(MaskF1 a, MaskF1 b) noexcept {
  return {a.m && b.m};
}
inline MaskF1 mask_or(MaskF1 a, MaskF1 b) noexcept {
  return {a.m || b.m};
}
// a where m, else b
inline VecF1 select(MaskF1 m, VecF1 a, VecF1 b) noexcept {
  return m.m ? a : b;
}
inline VecI1 select(MaskF1 m, VecI1 a, VecI1 b) noexcept {
  return m.m ? a : b;
}

inline VecI1 as_int(VecF1 a) noexcept {
  std::int32_t i;
  std::memcpy(&i, &a.v, sizeof i);
  return {i};
}
inline VecF1 as_float(VecI1 a) noexcept {
  float f;
  std::memcpy(&f, &a.v, sizeof f);
  return {f};
}
// value conversion, exact for |i| < 2^24 (the only use)
inline VecF1 to_float(VecI1 a) noexcept {
  return {static_cast<float>(a.v)};
}
// integer ops wrap like the vector ones (done in uint32 to stay defined)
inline VecI1 operator+(VecI1 a, VecI1 b) noexcept {
  return {
      static_cast<std::int32_t>(static_cast<std::uint32_t>(a.v) + static_cast<std::uint32_t>(b.v))};
}
inline VecI1 operator-(VecI1 a, VecI1 b) noexcept {
  return {
      static_cast<std::int32_t>(static_cast<std::uint32_t>(a.v) - static_cast<std::uint32_t>(b.v))};
}
inline VecI1 operator&(VecI1 a, VecI1 b) noexcept {
  return {a.v & b.v};
}
inline VecI1 operator|(VecI1 a, VecI1 b) noexcept {
  return {a.v | b.v};
}
inline VecI1 operator^(VecI1 a, VecI1 b) noexcept {
  return {a.v ^ b.v};
}
template <int K>
inline VecI1 sll(VecI1 a) noexcept {
  return {static_cast<std::int32_t>(static_cast<std::uint32_t>(a.v) << K)};
}
template <int K>
inline VecI1 srl(VecI1 a) noexcept {
  return {static_cast<std::int32_t>(static_cast<std::uint32_t>(a.v) >> K)};
}
template <int K>
inline VecI1 sra(VecI1 a) noexcept {
  return {a.v >> K};  // arithmetic in C++20
}

// W x W transpose in registers: lane j of r[i] goes to lane i of r[j] (a copy, so exact)
inline void transpose(VecF1 (&)[1]) noexcept {}

// ---- AVX2 + FMA (W = 8) -------------------------------------------------------------------------
#if defined(__AVX2__) && defined(__FMA__)
struct VecI8 {
  __m256i v;
  static VecI8 set1(std::int32_t x) noexcept { return {_mm256_set1_epi32(x)}; }
};
struct MaskF8 {
  __m256 m;  // all-ones lanes where true
};
namespace detail8 {
// lanes i < n set (n <= 8)
inline __m256i prefix_mask(std::size_t n) noexcept {
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(n)), iota);
}
}  // namespace detail8
struct VecF8 {
  static constexpr int W = 8;
  using I = VecI8;
  using M = MaskF8;
  __m256 v;

  static VecF8 set1(float x) noexcept { return {_mm256_set1_ps(x)}; }
  static VecF8 zero() noexcept { return {_mm256_setzero_ps()}; }
  static VecF8 load(const float* p) noexcept { return {_mm256_load_ps(p)}; }
  static VecF8 loadu(const float* p) noexcept { return {_mm256_loadu_ps(p)}; }
  static VecF8 loadu_partial(const float* p, std::size_t n) noexcept {
    return {_mm256_maskload_ps(p, detail8::prefix_mask(n))};
  }
  void store(float* p) const noexcept { _mm256_store_ps(p, v); }
  void storeu(float* p) const noexcept { _mm256_storeu_ps(p, v); }
  void storeu_partial(float* p, std::size_t n) const noexcept {
    _mm256_maskstore_ps(p, detail8::prefix_mask(n), v);
  }
  static MaskF8 first(int n) noexcept {
    return {_mm256_castsi256_ps(detail8::prefix_mask(static_cast<std::size_t>(n)))};
  }
  static VecF8 loadu_masked(const float* p, MaskF8 m) noexcept {
    return {_mm256_maskload_ps(p, _mm256_castps_si256(m.m))};
  }
  void storeu_masked(float* p, MaskF8 m) const noexcept {
    _mm256_maskstore_ps(p, _mm256_castps_si256(m.m), v);
  }
};

inline VecF8 operator+(VecF8 a, VecF8 b) noexcept {
  return {_mm256_add_ps(a.v, b.v)};
}
inline VecF8 operator-(VecF8 a, VecF8 b) noexcept {
  return {_mm256_sub_ps(a.v, b.v)};
}
inline VecF8 operator*(VecF8 a, VecF8 b) noexcept {
  return {_mm256_mul_ps(a.v, b.v)};
}
inline VecF8 operator/(VecF8 a, VecF8 b) noexcept {
  return {_mm256_div_ps(a.v, b.v)};
}
inline VecF8 operator-(VecF8 a) noexcept {
  return {_mm256_xor_ps(a.v, _mm256_set1_ps(-0.0f))};
}
inline VecF8 fma(VecF8 a, VecF8 b, VecF8 c) noexcept {
  return {_mm256_fmadd_ps(a.v, b.v, c.v)};
}
inline VecF8 fnma(VecF8 a, VecF8 b, VecF8 c) noexcept {
  return {_mm256_fnmadd_ps(a.v, b.v, c.v)};
}
inline VecF8 min(VecF8 a, VecF8 b) noexcept {
  return {_mm256_min_ps(a.v, b.v)};
}
inline VecF8 max(VecF8 a, VecF8 b) noexcept {
  return {_mm256_max_ps(a.v, b.v)};
}
inline VecF8 sqrt(VecF8 a) noexcept {
  return {_mm256_sqrt_ps(a.v)};
}
inline VecF8 abs(VecF8 a) noexcept {
  return {_mm256_andnot_ps(_mm256_set1_ps(-0.0f), a.v)};
}
inline MaskF8 lt(VecF8 a, VecF8 b) noexcept {
  return {_mm256_cmp_ps(a.v, b.v, _CMP_LT_OQ)};
}
inline MaskF8 le(VecF8 a, VecF8 b) noexcept {
  return {_mm256_cmp_ps(a.v, b.v, _CMP_LE_OQ)};
}
inline MaskF8 gt(VecF8 a, VecF8 b) noexcept {
  return {_mm256_cmp_ps(a.v, b.v, _CMP_GT_OQ)};
}
inline MaskF8 ge(VecF8 a, VecF8 b) noexcept {
  return {_mm256_cmp_ps(a.v, b.v, _CMP_GE_OQ)};
}
inline MaskF8 eq(VecF8 a, VecF8 b) noexcept {
  return {_mm256_cmp_ps(a.v, b.v, _CMP_EQ_OQ)};
}
inline MaskF8 mask_and(MaskF8 a, MaskF8 b) noexcept {
  return {_mm256_and_ps(a.m, b.m)};
}
inline MaskF8 mask_or(MaskF8 a, MaskF8 b) noexcept {
  return {_mm256_or_ps(a.m, b.m)};
}
inline VecF8 select(MaskF8 m, VecF8 a, VecF8 b) noexcept {
  return {_mm256_blendv_ps(b.v, a.v, m.m)};
}
inline VecI8 select(MaskF8 m, VecI8 a, VecI8 b) noexcept {
  return {_mm256_castps_si256(
      _mm256_blendv_ps(_mm256_castsi256_ps(b.v), _mm256_castsi256_ps(a.v), m.m))};
}

inline VecI8 as_int(VecF8 a) noexcept {
  return {_mm256_castps_si256(a.v)};
}
inline VecF8 as_float(VecI8 a) noexcept {
  return {_mm256_castsi256_ps(a.v)};
}
inline VecF8 to_float(VecI8 a) noexcept {
  return {_mm256_cvtepi32_ps(a.v)};
}
inline VecI8 operator+(VecI8 a, VecI8 b) noexcept {
  return {_mm256_add_epi32(a.v, b.v)};
}
inline VecI8 operator-(VecI8 a, VecI8 b) noexcept {
  return {_mm256_sub_epi32(a.v, b.v)};
}
inline VecI8 operator&(VecI8 a, VecI8 b) noexcept {
  return {_mm256_and_si256(a.v, b.v)};
}
inline VecI8 operator|(VecI8 a, VecI8 b) noexcept {
  return {_mm256_or_si256(a.v, b.v)};
}
inline VecI8 operator^(VecI8 a, VecI8 b) noexcept {
  return {_mm256_xor_si256(a.v, b.v)};
}
template <int K>
inline VecI8 sll(VecI8 a) noexcept {
  return {_mm256_slli_epi32(a.v, K)};
}
template <int K>
inline VecI8 srl(VecI8 a) noexcept {
  return {_mm256_srli_epi32(a.v, K)};
}
template <int K>
inline VecI8 sra(VecI8 a) noexcept {
  return {_mm256_srai_epi32(a.v, K)};
}

inline void transpose(VecF8 (&r)[8]) noexcept {
  __m256 t[8], u[8];
#pragma GCC unroll 4
  for (int i = 0; i < 4; ++i) {
    t[2 * i] = _mm256_unpacklo_ps(r[2 * i].v, r[2 * i + 1].v);
    t[2 * i + 1] = _mm256_unpackhi_ps(r[2 * i].v, r[2 * i + 1].v);
  }
#pragma GCC unroll 2
  for (int q = 0; q < 2; ++q) {  // rows 4q..4q+3: u[4q + j] holds columns j, j + 4
    u[4 * q] = _mm256_shuffle_ps(t[4 * q], t[4 * q + 2], 0x44);
    u[4 * q + 1] = _mm256_shuffle_ps(t[4 * q], t[4 * q + 2], 0xEE);
    u[4 * q + 2] = _mm256_shuffle_ps(t[4 * q + 1], t[4 * q + 3], 0x44);
    u[4 * q + 3] = _mm256_shuffle_ps(t[4 * q + 1], t[4 * q + 3], 0xEE);
  }
#pragma GCC unroll 4
  for (int j = 0; j < 4; ++j) {
    r[j].v = _mm256_permute2f128_ps(u[j], u[4 + j], 0x20);
    r[j + 4].v = _mm256_permute2f128_ps(u[j], u[4 + j], 0x31);
  }
}
#endif  // __AVX2__ && __FMA__

// ---- AVX-512 (W = 16) ---------------------------------------------------------------------------
#if defined(__AVX512F__)
// full-mask maskz forms stand in for the intrinsics that start from _mm512_undefined_*, which
// trip GCC 12's -Wmaybe-uninitialized; the results are the same
inline constexpr __mmask16 kAll16 = 0xffff;
struct VecI16 {
  __m512i v;
  static VecI16 set1(std::int32_t x) noexcept { return {_mm512_set1_epi32(x)}; }
};
struct MaskF16 {
  __mmask16 m;
};
struct VecF16 {
  static constexpr int W = 16;
  using I = VecI16;
  using M = MaskF16;
  __m512 v;

  static __mmask16 prefix(std::size_t n) noexcept {
    return static_cast<__mmask16>((1u << n) - 1u);  // n <= 16
  }
  static VecF16 set1(float x) noexcept { return {_mm512_set1_ps(x)}; }
  static VecF16 zero() noexcept { return {_mm512_setzero_ps()}; }
  static VecF16 load(const float* p) noexcept { return {_mm512_load_ps(p)}; }
  static VecF16 loadu(const float* p) noexcept { return {_mm512_loadu_ps(p)}; }
  static VecF16 loadu_partial(const float* p, std::size_t n) noexcept {
    return {_mm512_maskz_loadu_ps(prefix(n), p)};
  }
  void store(float* p) const noexcept { _mm512_store_ps(p, v); }
  void storeu(float* p) const noexcept { _mm512_storeu_ps(p, v); }
  void storeu_partial(float* p, std::size_t n) const noexcept {
    _mm512_mask_storeu_ps(p, prefix(n), v);
  }
  static MaskF16 first(int n) noexcept { return {prefix(static_cast<std::size_t>(n))}; }
  static VecF16 loadu_masked(const float* p, MaskF16 m) noexcept {
    return {_mm512_maskz_loadu_ps(m.m, p)};
  }
  void storeu_masked(float* p, MaskF16 m) const noexcept { _mm512_mask_storeu_ps(p, m.m, v); }
};

inline VecF16 operator+(VecF16 a, VecF16 b) noexcept {
  return {_mm512_add_ps(a.v, b.v)};
}
inline VecF16 operator-(VecF16 a, VecF16 b) noexcept {
  return {_mm512_sub_ps(a.v, b.v)};
}
inline VecF16 operator*(VecF16 a, VecF16 b) noexcept {
  return {_mm512_mul_ps(a.v, b.v)};
}
inline VecF16 operator/(VecF16 a, VecF16 b) noexcept {
  return {_mm512_div_ps(a.v, b.v)};
}
inline VecF16 operator-(VecF16 a) noexcept {
  return {_mm512_castsi512_ps(
      _mm512_xor_si512(_mm512_castps_si512(a.v), _mm512_set1_epi32(INT32_MIN)))};
}
inline VecF16 fma(VecF16 a, VecF16 b, VecF16 c) noexcept {
  return {_mm512_fmadd_ps(a.v, b.v, c.v)};
}
inline VecF16 fnma(VecF16 a, VecF16 b, VecF16 c) noexcept {
  return {_mm512_fnmadd_ps(a.v, b.v, c.v)};
}
inline VecF16 min(VecF16 a, VecF16 b) noexcept {
  return {_mm512_maskz_min_ps(kAll16, a.v, b.v)};
}
inline VecF16 max(VecF16 a, VecF16 b) noexcept {
  return {_mm512_maskz_max_ps(kAll16, a.v, b.v)};
}
inline VecF16 sqrt(VecF16 a) noexcept {
  return {_mm512_maskz_sqrt_ps(kAll16, a.v)};
}
inline VecF16 abs(VecF16 a) noexcept {
  return {_mm512_castsi512_ps(
      _mm512_and_si512(_mm512_castps_si512(a.v), _mm512_set1_epi32(INT32_MAX)))};
}
inline MaskF16 lt(VecF16 a, VecF16 b) noexcept {
  return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_LT_OQ)};
}
inline MaskF16 le(VecF16 a, VecF16 b) noexcept {
  return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_LE_OQ)};
}
inline MaskF16 gt(VecF16 a, VecF16 b) noexcept {
  return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_GT_OQ)};
}
inline MaskF16 ge(VecF16 a, VecF16 b) noexcept {
  return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_GE_OQ)};
}
inline MaskF16 eq(VecF16 a, VecF16 b) noexcept {
  return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_EQ_OQ)};
}
inline MaskF16 mask_and(MaskF16 a, MaskF16 b) noexcept {
  return {static_cast<__mmask16>(a.m & b.m)};
}
inline MaskF16 mask_or(MaskF16 a, MaskF16 b) noexcept {
  return {static_cast<__mmask16>(a.m | b.m)};
}
inline VecF16 select(MaskF16 m, VecF16 a, VecF16 b) noexcept {
  return {_mm512_mask_blend_ps(m.m, b.v, a.v)};
}
inline VecI16 select(MaskF16 m, VecI16 a, VecI16 b) noexcept {
  return {_mm512_mask_blend_epi32(m.m, b.v, a.v)};
}

inline VecI16 as_int(VecF16 a) noexcept {
  return {_mm512_castps_si512(a.v)};
}
inline VecF16 as_float(VecI16 a) noexcept {
  return {_mm512_castsi512_ps(a.v)};
}
inline VecF16 to_float(VecI16 a) noexcept {
  return {_mm512_maskz_cvtepi32_ps(kAll16, a.v)};
}
inline VecI16 operator+(VecI16 a, VecI16 b) noexcept {
  return {_mm512_add_epi32(a.v, b.v)};
}
inline VecI16 operator-(VecI16 a, VecI16 b) noexcept {
  return {_mm512_sub_epi32(a.v, b.v)};
}
inline VecI16 operator&(VecI16 a, VecI16 b) noexcept {
  return {_mm512_and_si512(a.v, b.v)};
}
inline VecI16 operator|(VecI16 a, VecI16 b) noexcept {
  return {_mm512_or_si512(a.v, b.v)};
}
inline VecI16 operator^(VecI16 a, VecI16 b) noexcept {
  return {_mm512_xor_si512(a.v, b.v)};
}
template <int K>
inline VecI16 sll(VecI16 a) noexcept {
  return {_mm512_maskz_slli_epi32(kAll16, a.v, K)};
}
template <int K>
inline VecI16 srl(VecI16 a) noexcept {
  return {_mm512_maskz_srli_epi32(kAll16, a.v, K)};
}
template <int K>
inline VecI16 sra(VecI16 a) noexcept {
  return {_mm512_maskz_srai_epi32(kAll16, a.v, K)};
}

inline void transpose(VecF16 (&r)[16]) noexcept {
  const __mmask8 f8 = 0xFF;
  __m512 t[16], u[16];
#pragma GCC unroll 8
  for (int i = 0; i < 8; ++i) {
    t[2 * i] = _mm512_maskz_unpacklo_ps(kAll16, r[2 * i].v, r[2 * i + 1].v);
    t[2 * i + 1] = _mm512_maskz_unpackhi_ps(kAll16, r[2 * i].v, r[2 * i + 1].v);
  }
#pragma GCC unroll 4
  for (int q = 0; q < 4; ++q) {  // rows 4q..4q+3: u[4q + j] holds columns 4L + j in lane L
    const __m512d t0 = _mm512_castps_pd(t[4 * q]), t1 = _mm512_castps_pd(t[4 * q + 1]);
    const __m512d t2 = _mm512_castps_pd(t[4 * q + 2]), t3 = _mm512_castps_pd(t[4 * q + 3]);
    u[4 * q] = _mm512_castpd_ps(_mm512_maskz_unpacklo_pd(f8, t0, t2));
    u[4 * q + 1] = _mm512_castpd_ps(_mm512_maskz_unpackhi_pd(f8, t0, t2));
    u[4 * q + 2] = _mm512_castpd_ps(_mm512_maskz_unpacklo_pd(f8, t1, t3));
    u[4 * q + 3] = _mm512_castpd_ps(_mm512_maskz_unpackhi_pd(f8, t1, t3));
  }
#pragma GCC unroll 4
  for (int j = 0; j < 4; ++j) {
    const __m512 lo = _mm512_maskz_shuffle_f32x4(kAll16, u[j], u[4 + j], 0x88);
    const __m512 hi = _mm512_maskz_shuffle_f32x4(kAll16, u[j], u[4 + j], 0xDD);
    const __m512 lo2 = _mm512_maskz_shuffle_f32x4(kAll16, u[8 + j], u[12 + j], 0x88);
    const __m512 hi2 = _mm512_maskz_shuffle_f32x4(kAll16, u[8 + j], u[12 + j], 0xDD);
    r[j].v = _mm512_maskz_shuffle_f32x4(kAll16, lo, lo2, 0x88);
    r[j + 8].v = _mm512_maskz_shuffle_f32x4(kAll16, lo, lo2, 0xDD);
    r[j + 4].v = _mm512_maskz_shuffle_f32x4(kAll16, hi, hi2, 0x88);
    r[j + 12].v = _mm512_maskz_shuffle_f32x4(kAll16, hi, hi2, 0xDD);
  }
}
#endif  // __AVX512F__

// ---- loop helpers -------------------------------------------------------------------------------
// y[i] = f(x[i]) over count elements: full vectors, then one masked partial vector for the tail.
// Every lane sees the same op sequence, so the result does not depend on W or on where the
// tail starts. In-place (y == x) is fine.
template <class V, class F>
inline void map1(std::size_t count, const float* x, float* y, F f) noexcept {
  constexpr std::size_t W = V::W;
  std::size_t i = 0;
  for (; i + W <= count; i += W) f(V::loadu(x + i)).storeu(y + i);
  if (i < count) f(V::loadu_partial(x + i, count - i)).storeu_partial(y + i, count - i);
}

}  // namespace CSRO_SIMD_ABI
}  // namespace csro::kernels::simd

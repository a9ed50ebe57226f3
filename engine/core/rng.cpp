#include "engine/core/rng.hpp"

#include <bit>
#include <cmath>

#include "engine/core/bytes.hpp"

namespace csro {
namespace {

constexpr std::uint32_t kMul0 = 0xD2511F53u, kMul1 = 0xCD9E8D57u;
constexpr std::uint32_t kWeyl0 = 0x9E3779B9u, kWeyl1 = 0xBB67AE85u;

constexpr std::uint64_t splitmix64(std::uint64_t x) noexcept {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

}  // namespace

std::array<std::uint32_t, 4> philox4x32_10(std::array<std::uint32_t, 4> c,
                                           std::array<std::uint32_t, 2> k) noexcept {
  for (int round = 0; round < 10; ++round) {
    const std::uint64_t p0 = static_cast<std::uint64_t>(kMul0) * c[0];
    const std::uint64_t p1 = static_cast<std::uint64_t>(kMul1) * c[2];
    c = {static_cast<std::uint32_t>(p1 >> 32) ^ c[1] ^ k[0], static_cast<std::uint32_t>(p1),
         static_cast<std::uint32_t>(p0 >> 32) ^ c[3] ^ k[1], static_cast<std::uint32_t>(p0)};
    k[0] += kWeyl0;
    k[1] += kWeyl1;
  }
  return c;
}

Rng::Rng(std::uint64_t seed, std::string_view purpose, std::uint64_t index) noexcept : s_{} {
  const std::uint64_t key = splitmix64(splitmix64(seed) ^ purpose_id(purpose));
  s_.key[0] = static_cast<std::uint32_t>(key);
  s_.key[1] = static_cast<std::uint32_t>(key >> 32);
  s_.block = 0;
  s_.index = index;
  s_.used = 4;
}

std::uint32_t Rng::next_u32() noexcept {
  if (s_.used == 4) {
    const auto out = philox4x32_10(
        {static_cast<std::uint32_t>(s_.block), static_cast<std::uint32_t>(s_.block >> 32),
         static_cast<std::uint32_t>(s_.index), static_cast<std::uint32_t>(s_.index >> 32)},
        {s_.key[0], s_.key[1]});
    for (int i = 0; i < 4; ++i) s_.buffer[i] = out[i];
    ++s_.block;
    s_.used = 0;
  }
  return s_.buffer[s_.used++];
}

std::uint64_t Rng::next_u64() noexcept {
  const std::uint64_t lo = next_u32();
  return lo | (static_cast<std::uint64_t>(next_u32()) << 32);
}

float Rng::uniform() noexcept {
  return static_cast<float>(next_u32() >> 8) * 0x1.0p-24f;
}

float Rng::uniform(float lo, float hi) noexcept {
  const float u = uniform();
  const float x = lo + (hi - lo) * u;
  return x < hi ? x : lo;  // rounding can land exactly on hi for wide ranges
}

double Rng::uniform_double() noexcept {
  return static_cast<double>(next_u64() >> 11) * 0x1.0p-53;
}

float Rng::normal() noexcept {
  if (s_.has_spare) {
    s_.has_spare = 0;
    return s_.spare_normal;
  }
  double u, v, s;
  do {
    u = 2.0 * uniform_double() - 1.0;
    v = 2.0 * uniform_double() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double f = std::sqrt(-2.0 * det_log(s) / s);  // sqrt is exact-rounded IEEE everywhere
  s_.spare_normal = static_cast<float>(v * f);
  s_.has_spare = 1;
  return static_cast<float>(u * f);
}

std::uint32_t Rng::below(std::uint32_t n) noexcept {
  std::uint64_t m = static_cast<std::uint64_t>(next_u32()) * n;
  std::uint32_t low = static_cast<std::uint32_t>(m);
  if (low < n) {
    const std::uint32_t threshold = (0u - n) % n;
    while (low < threshold) {
      m = static_cast<std::uint64_t>(next_u32()) * n;
      low = static_cast<std::uint32_t>(m);
    }
  }
  return static_cast<std::uint32_t>(m >> 32);
}

std::int64_t Rng::range(std::int64_t lo, std::int64_t hi) noexcept {
  const std::uint64_t span = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo);
  if (span < 0xffffffffull) return lo + below(static_cast<std::uint32_t>(span + 1));
  // wide ranges: rejection on 64-bit draws
  const std::uint64_t n = span + 1;  // wraps to 0 for the full range
  if (n == 0) return static_cast<std::int64_t>(next_u64());
  const std::uint64_t limit = ~0ull - (~0ull % n);
  std::uint64_t x;
  do x = next_u64();
  while (x >= limit);
  return lo + static_cast<std::int64_t>(x % n);
}

double det_log(double x) noexcept {
  // x = m * 2^e with m in [sqrt(1/2), sqrt(2)); log m = 2 atanh(s), s = (m-1)/(m+1), |s| < 0.172
  if (!(x > 0.0)) return x == 0.0 ? -HUGE_VAL : NAN;
  std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  int e = static_cast<int>((bits >> 52) & 0x7ff);
  if (e == 0) {  // subnormal: scale into the normal range first
    x *= 0x1.0p54;
    bits = std::bit_cast<std::uint64_t>(x);
    e = static_cast<int>((bits >> 52) & 0x7ff) - 54;
  }
  e -= 1023;
  double m = std::bit_cast<double>((bits & 0x000fffffffffffffull) | 0x3ff0000000000000ull);
  if (m > 1.4142135623730951) {
    m *= 0.5;
    ++e;
  }
  const double s = (m - 1.0) / (m + 1.0);
  const double s2 = s * s;
  // atanh series to s^23: the first omitted term is below 2^-60 relative
  double poly = 1.0 / 23.0;
  for (int k = 21; k >= 1; k -= 2) poly = poly * s2 + 1.0 / k;
  return 2.0 * s * poly + e * 0.6931471805599453;
}

void append_rng_state(ByteWriter& out, const Rng::State& s) {
  out.put(s.key[0]);
  out.put(s.key[1]);
  out.put(s.block);
  out.put(s.index);
  for (std::uint32_t w : s.buffer) out.put(w);
  out.put(s.used);
  out.put(s.has_spare);
  out.put(s.spare_normal);
}

Rng::State read_rng_state(ByteReader& in) {
  in.require(kRngStateBytes);
  Rng::State s{};
  s.key[0] = in.get<std::uint32_t>();
  s.key[1] = in.get<std::uint32_t>();
  s.block = in.get<std::uint64_t>();
  s.index = in.get<std::uint64_t>();
  for (std::uint32_t& w : s.buffer) w = in.get<std::uint32_t>();
  s.used = in.get<std::uint32_t>();
  s.has_spare = in.get<std::uint32_t>();
  s.spare_normal = in.get<float>();
  return s;
}

}  // namespace csro

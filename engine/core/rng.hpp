// Counter-based random streams (Philox4x32-10, Salmon et al., SC'11).
//
// A stream is keyed by (seed, purpose, index): the key comes from (seed, purpose) and the index
// selects a disjoint counter range, so task 17's "collect" stream is the same numbers whichever
// thread or process draws it, and no two streams overlap. The state is a few integers, which
// checkpoints save and restore exactly.
//
// Every derived distribution is written out here (no <random> distributions: their output is not
// specified across standard library versions), including the log used by the normal sampler.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "engine/core/fnv.hpp"

namespace csro {

// One Philox4x32-10 block: 4 output words from a 128-bit counter and a 64-bit key.
std::array<std::uint32_t, 4> philox4x32_10(std::array<std::uint32_t, 4> counter,
                                           std::array<std::uint32_t, 2> key) noexcept;

// Purpose names become 64-bit stream ids at compile time.
constexpr std::uint64_t purpose_id(std::string_view purpose) noexcept {
  return fnv1a64(purpose);
}

class Rng {
 public:
  struct State {
    std::uint32_t key[2];
    std::uint64_t block;  // next counter block
    std::uint64_t index;  // stream index (high counter words)
    std::uint32_t buffer[4];
    std::uint32_t used;  // words of buffer already consumed (4 = empty)
    std::uint32_t has_spare;
    float spare_normal;
  };

  Rng(std::uint64_t seed, std::string_view purpose, std::uint64_t index) noexcept;
  explicit Rng(const State& state) noexcept : s_(state) {}

  std::uint32_t next_u32() noexcept;
  std::uint64_t next_u64() noexcept;
  // [0, 1) with 24 random bits.
  float uniform() noexcept;
  // [lo, hi).
  float uniform(float lo, float hi) noexcept;
  // [0, 1) with 53 random bits.
  double uniform_double() noexcept;
  // Standard normal (Marsaglia's polar method; caches the second value of each pair).
  float normal() noexcept;
  // Uniform integer in [0, n) without modulo bias (Lemire's multiply-shift with rejection); n > 0.
  std::uint32_t below(std::uint32_t n) noexcept;
  // Uniform integer in [lo, hi], lo <= hi.
  std::int64_t range(std::int64_t lo, std::int64_t hi) noexcept;

  const State& state() const noexcept { return s_; }

 private:
  State s_;
};

class ByteWriter;
class ByteReader;

// An Rng::State in a binary file: its fields in declaration order, each little-endian, without
// the struct's padding bytes (the same state gives the same bytes).
inline constexpr std::size_t kRngStateBytes = 2 * 4 + 2 * 8 + 4 * 4 + 4 + 4 + 4;
void append_rng_state(ByteWriter& out, const Rng::State& s);
// Reads kRngStateBytes written by append_rng_state (csro::Error from `in` when fewer are left).
Rng::State read_rng_state(ByteReader& in);

// Natural log in double precision from +, *, / only, so it is the same on every libm.
double det_log(double x) noexcept;

}  // namespace csro

// FNV-1a 64, the one copy: the RNG streams' purpose ids (at compile time), the config hash and the
// checkpoint checksum. Cheap, and every single-byte change alters it (each step is a bijection of
// the state); not collision-resistant, which is what SHA-256 (engine/data/hash.hpp) is for.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace csro {

inline constexpr std::uint64_t kFnv1a64Offset = 0xcbf29ce484222325ull;
inline constexpr std::uint64_t kFnv1a64Prime = 0x100000001b3ull;

// FNV-1a 64 of bytes; pass a previous result as `state` to hash in pieces.
constexpr std::uint64_t fnv1a64(std::string_view bytes,
                                std::uint64_t state = kFnv1a64Offset) noexcept {
  for (const char c : bytes) {
    state ^= static_cast<unsigned char>(c);
    state *= kFnv1a64Prime;
  }
  return state;
}

inline std::uint64_t fnv1a64(std::span<const std::byte> bytes,
                             std::uint64_t state = kFnv1a64Offset) noexcept {
  for (const std::byte b : bytes) {
    state ^= static_cast<std::uint8_t>(b);
    state *= kFnv1a64Prime;
  }
  return state;
}

}  // namespace csro

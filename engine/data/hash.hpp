// Content hashes for durability and determinism checks.
//
// FNV-1a 64 is the checkpoint checksum: cheap, and every single-byte change alters it (each step
// is a bijection of the state). SHA-256 (Nettle) names a file's bytes in determinism tests, the
// datasets' checksum and results.json's digests, where a collision-resistant digest is wanted.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include <nettle/sha2.h>

#include "engine/core/fnv.hpp"

namespace csro {

// Incremental SHA-256: Nettle's (Debian nettle-dev), the library the project uses for hashes.
class Sha256 {
 public:
  Sha256() noexcept;
  void update(std::span<const std::byte> bytes) noexcept;
  // The digest; the object must not be updated afterwards.
  std::array<std::uint8_t, 32> finish() noexcept;

 private:
  sha256_ctx ctx_;
};

// Lowercase hex of a SHA-256 digest.
std::string to_hex(const std::array<std::uint8_t, 32>& digest);
// Lowercase hex of the SHA-256 of bytes.
std::string sha256_hex(std::span<const std::byte> bytes);
// Lowercase hex of the SHA-256 of a file's contents; throws csro::Error naming the path when it
// cannot be read.
std::string sha256_file(const std::filesystem::path& path);
// FNV-1a 64 of a file's contents; throws csro::Error like sha256_file.
std::uint64_t fnv1a64_file(const std::filesystem::path& path);

}  // namespace csro

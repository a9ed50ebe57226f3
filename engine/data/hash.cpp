#include "engine/data/hash.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>
#include <vector>

#include "engine/core/error.hpp"

namespace csro {

namespace {

[[noreturn]] void fail_io(const std::filesystem::path& path, std::string message) {
  ErrorInfo info;
  info.file = path.string();
  info.message = std::move(message);
  info.exit_code = 1;
  throw Error(std::move(info));
}

// reads a whole file in blocks and feeds each block to `sink`.
template <class Sink>
void for_each_block(const std::filesystem::path& path, Sink&& sink) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    fail_io(path, std::string("cannot open for hashing: ") + std::strerror(errno));
  }
  std::vector<std::byte> buf(1 << 16);
  for (;;) {
    const std::size_t n = std::fread(buf.data(), 1, buf.size(), f);
    if (n > 0) sink(std::span<const std::byte>(buf.data(), n));
    if (n < buf.size()) break;
  }
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) fail_io(path, "read error while hashing");
}

}  // namespace

Sha256::Sha256() noexcept {
  sha256_init(&ctx_);
}

void Sha256::update(std::span<const std::byte> bytes) noexcept {
  sha256_update(&ctx_, bytes.size(), reinterpret_cast<const std::uint8_t*>(bytes.data()));
}

std::array<std::uint8_t, 32> Sha256::finish() noexcept {
  std::array<std::uint8_t, 32> out{};
  sha256_digest(&ctx_, out.size(), out.data());
  return out;
}

std::string to_hex(const std::array<std::uint8_t, 32>& digest) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s(64, '0');
  for (std::size_t i = 0; i < digest.size(); ++i) {
    s[2 * i] = kDigits[digest[i] >> 4];
    s[2 * i + 1] = kDigits[digest[i] & 15];
  }
  return s;
}

std::string sha256_hex(std::span<const std::byte> bytes) {
  Sha256 h;
  h.update(bytes);
  return to_hex(h.finish());
}

std::string sha256_file(const std::filesystem::path& path) {
  Sha256 h;
  for_each_block(path, [&](std::span<const std::byte> b) { h.update(b); });
  return to_hex(h.finish());
}

std::uint64_t fnv1a64_file(const std::filesystem::path& path) {
  std::uint64_t state = kFnv1a64Offset;
  for_each_block(path, [&](std::span<const std::byte> b) { state = fnv1a64(b, state); });
  return state;
}

}  // namespace csro

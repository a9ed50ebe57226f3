#include <algorithm>
#include <cstddef>
#include <span>
#include <string>

#include <doctest/doctest.h>

#include "engine/core/error.hpp"
#include "engine/data/hash.hpp"
#include "tests/support/error_text.hpp"
#include "tests/support/temp_dir.hpp"

namespace {
std::span<const std::byte> as_bytes(const std::string& s) {
  return std::as_bytes(std::span<const char>(s.data(), s.size()));
}
}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("sha256: FIPS 180-4 example vectors") {
    CHECK(csro::sha256_hex(as_bytes("")) ==
          "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    CHECK(csro::sha256_hex(as_bytes("abc")) ==
          "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    CHECK(csro::sha256_hex(as_bytes("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")) ==
          "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    // 55 and 56 bytes straddle the one-block / two-block padding boundary
    CHECK(csro::sha256_hex(as_bytes(std::string(55, 'a'))) ==
          "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
    CHECK(csro::sha256_hex(as_bytes(std::string(56, 'a'))) ==
          "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  }

  TEST_CASE("sha256: a million a in uneven pieces equals the one-shot digest") {
    const std::string million(1000000, 'a');
    csro::Sha256 h;
    std::size_t pos = 0;
    for (std::size_t step = 1; pos < million.size(); step = step * 3 % 1031 + 1) {
      const std::size_t n = std::min(step, million.size() - pos);
      h.update(as_bytes(million.substr(pos, n)));
      pos += n;
    }
    const auto digest = h.finish();
    CHECK(digest[0] == 0xcd);
    CHECK(digest[31] == 0xd0);
    CHECK(csro::sha256_hex(as_bytes(million)) ==
          "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  }

  TEST_CASE("fnv1a64: known values and piecewise hashing") {
    CHECK(csro::fnv1a64(as_bytes("")) == 0xcbf29ce484222325ull);
    CHECK(csro::fnv1a64(as_bytes("a")) == 0xaf63dc4c8601ec8cull);
    CHECK(csro::fnv1a64(as_bytes("foobar")) == 0x85944171f73967e8ull);
    CHECK(csro::fnv1a64(as_bytes("bar"), csro::fnv1a64(as_bytes("foo"))) == 0x85944171f73967e8ull);
  }

  TEST_CASE("file hashes match the in-memory ones and a missing file is named") {
    csro::test::TempDir dir("hash");
    std::string content(200000, '\0');
    for (std::size_t i = 0; i < content.size(); ++i) content[i] = static_cast<char>(i * 131 % 251);
    csro::test::write_bytes(dir / "blob.bin", content);
    CHECK(csro::sha256_file(dir / "blob.bin") == csro::sha256_hex(as_bytes(content)));
    CHECK(csro::fnv1a64_file(dir / "blob.bin") == csro::fnv1a64(as_bytes(content)));
    const auto missing = dir / "nope.bin";
    const auto e = csro::test::catch_error([&] { (void)csro::sha256_file(missing); });
    CHECK(e.thrown);
    CHECK(e.has(missing.string()));
    CHECK(e.exit_code == 1);
  }
}

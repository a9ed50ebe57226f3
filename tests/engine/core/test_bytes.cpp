// core/bytes: the one byte serialiser (checkpoint sections, network parameters, RNG states).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "engine/core/bytes.hpp"
#include "engine/core/error.hpp"
#include "tests/support/error_text.hpp"

using csro::ByteReader;
using csro::ByteWriter;
using csro::test::catch_error;

namespace {

std::vector<unsigned> as_uints(std::span<const std::byte> b) {
  std::vector<unsigned> out;
  for (std::byte x : b) out.push_back(static_cast<unsigned>(x));
  return out;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("bytes: values are little-endian, field by field, with no padding") {
    ByteWriter w;
    w.put<std::uint8_t>(0xab);
    w.put<std::uint32_t>(0x01020304u);
    w.put<std::int16_t>(-2);
    w.put_string("hi");
    w.put_chars("TAG");
    CHECK(as_uints(w.bytes()) ==
          std::vector<unsigned>{0xab, 4, 3, 2, 1, 0xfe, 0xff, 2, 0, 0, 0, 'h', 'i', 'T', 'A', 'G'});
  }

  TEST_CASE("bytes: what the writer wrote reads back, and a writer appends to what it is given") {
    const std::vector<float> floats = {1.5f, -0.0f, 3e-38f};
    ByteWriter first;
    first.put<std::int64_t>(-7);
    ByteWriter w(std::move(first).release());  // appends after the first value
    w.put_array(std::span<const float>(floats));
    w.put_string("");
    w.put<double>(0.1);
    const std::vector<std::byte> bytes = std::move(w).release();
    CHECK(bytes.size() == 8 + 12 + 4 + 8);

    ByteReader r(bytes, "mem", "test");
    CHECK(r.get<std::int64_t>() == -7);
    std::vector<float> back(3);
    r.get_array(std::span<float>(back));
    CHECK(std::memcmp(back.data(), floats.data(), 12) == 0);  // -0.0f keeps its sign bit
    CHECK(r.get_string().empty());
    CHECK(r.offset() == 24);
    CHECK(r.get<double>() == 0.1);
    CHECK(r.remaining() == 0);
    r.finish();
  }

  TEST_CASE("bytes: reading past the end names the origin, what, the offset and the sizes") {
    ByteWriter w;
    w.put<std::uint32_t>(5);
    ByteReader r(w.bytes(), "run/latest.ckpt", "policy");
    (void)r.get<std::uint16_t>();
    auto e = catch_error([&] { (void)r.get<std::uint32_t>(); });
    CAPTURE(e.text);
    CHECK(e.has("run/latest.ckpt"));
    CHECK(e.has("'policy'"));
    CHECK(e.has("too short: reading 4 bytes at offset 2"));
    CHECK(e.has("at least 6 bytes"));
    CHECK(r.offset() == 2);  // a failed read moves nothing
    // a string's length is checked against what is left before anything is allocated
    ByteReader s(w.bytes(), "f", "name");  // length 5, no characters behind it
    e = catch_error([&] { (void)s.get_string(); });
    CHECK(e.has("reading 5 bytes at offset 4"));
    // bytes left over: the reader and the writer disagree on the layout
    ByteReader left(w.bytes(), "f", "section");
    (void)left.get<std::uint8_t>();
    e = catch_error([&] { left.finish(); });
    CHECK(e.has("3 bytes left unread"));
  }

  TEST_CASE("bytes: require checks a whole block before anything is read") {
    const std::vector<std::byte> bytes(10);
    ByteReader r(bytes, "f", "block");
    r.require(10);
    CHECK(catch_error([&] { r.require(11); }).thrown);
    CHECK(r.get_view(4).size() == 4);
    CHECK(r.remaining() == 6);
  }
}

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <set>
#include <vector>

#include <doctest/doctest.h>

#include "engine/core/bytes.hpp"
#include "engine/core/error.hpp"
#include "engine/core/rng.hpp"

using csro::Rng;

TEST_SUITE("unit") {
  TEST_CASE("philox4x32-10 known answers (Random123 kat_vectors)") {
    using A4 = std::array<std::uint32_t, 4>;
    CHECK(csro::philox4x32_10({0, 0, 0, 0}, {0, 0}) ==
          A4{0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8});
    CHECK(csro::philox4x32_10({~0u, ~0u, ~0u, ~0u}, {~0u, ~0u}) ==
          A4{0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd});
    CHECK(csro::philox4x32_10({0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344},
                              {0xa4093822, 0x299f31d0}) ==
          A4{0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1});
  }

  TEST_CASE("streams: same key same numbers - purpose - index and seed each change them") {
    Rng a(7, "collect", 17), b(7, "collect", 17);
    std::vector<std::uint32_t> xa, xb;
    for (int i = 0; i < 64; ++i) {
      xa.push_back(a.next_u32());
      xb.push_back(b.next_u32());
    }
    CHECK(xa == xb);
    auto first = [](Rng r) {
      return std::array<std::uint32_t, 3>{r.next_u32(), r.next_u32(), r.next_u32()};
    };
    const auto base = first(Rng(7, "collect", 17));
    CHECK(first(Rng(7, "collect", 16)) != base);
    CHECK(first(Rng(7, "train", 17)) != base);
    CHECK(first(Rng(8, "collect", 17)) != base);
  }

  TEST_CASE("streams: a task's stream does not depend on which other streams were drawn first") {
    // Drawing task 3 after tasks 0..2 (one thread) or alone (another thread) gives the same
    // numbers.
    std::vector<float> alone, after;
    {
      Rng r(1, "collect", 3);
      for (int i = 0; i < 10; ++i) alone.push_back(r.normal());
    }
    for (int task = 0; task < 4; ++task) {
      Rng r(1, "collect", static_cast<std::uint64_t>(task));
      for (int i = 0; i < 10; ++i) {
        const float x = r.normal();
        if (task == 3) after.push_back(x);
      }
    }
    CHECK(alone == after);
  }

  TEST_CASE("streams: state round-trips exactly (checkpoints resume the same sequence)") {
    Rng r(3, "eval", 0);
    for (int i = 0; i < 5; ++i) r.normal();  // leaves a cached spare normal and a partial block
    Rng copy(r.state());
    for (int i = 0; i < 50; ++i) {
      CHECK(copy.normal() == r.normal());
      CHECK(copy.next_u32() == r.next_u32());
    }
  }

  TEST_CASE("distributions: statistical sanity (moments - ranges - histogram)") {
    Rng r(42, "stats", 0);
    constexpr int n = 200000;
    double sum = 0, sum2 = 0, usum = 0;
    int buckets[10] = {};
    for (int i = 0; i < n; ++i) {
      const double x = r.normal();
      sum += x;
      sum2 += x * x;
      const float u = r.uniform();
      REQUIRE(u >= 0.0f);
      REQUIRE(u < 1.0f);
      usum += u;
      buckets[static_cast<int>(u * 10)]++;
    }
    const double mean = sum / n, var = sum2 / n - mean * mean;
    CHECK(std::abs(mean) < 0.01);  // 4.5 sigma
    CHECK(std::abs(var - 1.0) < 0.015);
    CHECK(std::abs(usum / n - 0.5) < 0.003);
    for (int b : buckets) CHECK(std::abs(b - n / 10) < 600);  // chi-square-ish, ~4.5 sigma each
    // integer ranges: every value hit, none outside
    std::set<std::int64_t> seen;
    for (int i = 0; i < 10000; ++i) {
      const auto k = r.range(-3, 3);
      REQUIRE(k >= -3);
      REQUIRE(k <= 3);
      seen.insert(k);
    }
    CHECK(seen.size() == 7);
    for (int i = 0; i < 1000; ++i) REQUIRE(r.below(30) < 30u);
    for (int i = 0; i < 1000; ++i) {
      const float x = r.uniform(-0.5f, 2.0f);
      REQUIRE(x >= -0.5f);
      REQUIRE(x < 2.0f);
    }
  }

  TEST_CASE("det_log agrees with libm to a few ulp over the whole range") {
    for (double x :
         {1e-300, 4.9e-324, 1e-10, 0.1, 0.5, 0.70710678, 1.0, 1.0000001, 2.0, 3.0, 1e10, 1e300}) {
      CAPTURE(x);
      CHECK(csro::det_log(x) == doctest::Approx(std::log(x)).epsilon(1e-15));
    }
    CHECK(csro::det_log(1.0) == 0.0);
  }
}

TEST_SUITE("unit") {
  TEST_CASE("rng state bytes: the trainer's field-by-field layout, and a stream that continues") {
    Rng a(11, "rng.bytes", 2);
    for (int i = 0; i < 5; ++i) (void)a.next_u32();
    (void)a.normal();  // leaves a spare normal: every field of the state is in use
    const Rng::State s = a.state();
    REQUIRE(s.has_spare == 1);

    csro::ByteWriter w;
    csro::append_rng_state(w, s);
    REQUIRE(w.size() == csro::kRngStateBytes);
    CHECK(csro::kRngStateBytes == 52);
    // the layout engine/csro/trainer.hpp has written into checkpoints: each field in order
    std::byte expected[csro::kRngStateBytes];
    std::size_t at = 0;
    auto put = [&](const auto& v) {
      REQUIRE(at + sizeof v <= sizeof expected);
      std::memcpy(expected + at, &v, sizeof v);
      at += sizeof v;
    };
    put(s.key[0]), put(s.key[1]), put(s.block), put(s.index);
    for (auto word : s.buffer) put(word);
    put(s.used), put(s.has_spare), put(s.spare_normal);
    CHECK(at == sizeof expected);
    CHECK(std::memcmp(w.bytes().data(), expected, sizeof expected) == 0);

    csro::ByteReader r(w.bytes(), "mem", "rng");
    Rng b(csro::read_rng_state(r));
    r.finish();
    for (int i = 0; i < 8; ++i) CHECK(b.next_u32() == a.next_u32());
    CHECK(b.normal() == a.normal());

    // fewer bytes than a state is an error, not a read past the end
    csro::ByteReader cut(w.bytes().first(csro::kRngStateBytes - 1), "mem", "rng");
    CHECK_THROWS_AS((void)csro::read_rng_state(cut), csro::Error);
  }
}

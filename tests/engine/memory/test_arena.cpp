#include <cstdint>
#include <string>

#include <doctest/doctest.h>

#include "engine/memory/arena.hpp"
#include "engine/memory/views.hpp"
#include "tests/support/fatal_guard.hpp"

using csro::Arena;

TEST_SUITE("unit") {
  TEST_CASE("arena: every allocation is 64-byte aligned - whatever the sizes before it") {
    Arena arena("align", 1 << 16);
    for (std::size_t bytes : {1u, 3u, 63u, 64u, 65u, 100u, 1000u}) {
      auto* p = arena.alloc<std::uint8_t>(bytes, "x");
      CHECK(reinterpret_cast<std::uintptr_t>(p) % 64 == 0);
    }
    auto* f = arena.alloc<float>(7, "floats");
    CHECK(reinterpret_cast<std::uintptr_t>(f) % 64 == 0);
  }

  TEST_CASE(
      "arena: marks release scratch and the space is reused - peak remembers the high water") {
    Arena arena("marks", 4096);
    float* persistent = arena.alloc<float>(16, "persistent");
    const std::size_t after_persistent = arena.used();
    void* first_scratch = nullptr;
    {
      Arena::Scope scope(arena);
      first_scratch = arena.alloc<float>(256, "scratch");
      CHECK(arena.used() == after_persistent + 1024);
      CHECK(arena.record_count() == 2);
    }
    CHECK(arena.used() == after_persistent);
    CHECK(arena.record_count() == 1);
    CHECK(arena.peak() == after_persistent + 1024);
    {
      Arena::Scope scope(arena);
      CHECK(arena.alloc<float>(8, "scratch2") == first_scratch);
    }
    CHECK(persistent != nullptr);
    const std::string report = arena.report();
    CHECK(report.find("persistent") != std::string::npos);
    CHECK(report.find("arena 'marks'") != std::string::npos);
  }

  TEST_CASE("arena: zeroed allocations are zero") {
    Arena arena("zero", 1024);
    {
      Arena::Scope s(arena);
      auto* p = arena.alloc<float>(32, "dirty");
      for (int i = 0; i < 32; ++i) p[i] = 1.0f;
    }
    auto* z = arena.alloc_zeroed<float>(32, "clean");
    for (int i = 0; i < 32; ++i) CHECK(z[i] == 0.0f);
  }

  TEST_CASE("arena: overflow is fatal and names the allocation and the sizes") {
    csro::test::FatalGuard guard;
    Arena arena("small", 256);
    arena.alloc<float>(32, "fits");
    std::string message;
    try {
      arena.alloc<float>(100, "too.big");
    } catch (const csro::test::FatalError& e) {
      message = e.what();
    }
    CHECK(message.find("small") != std::string::npos);
    CHECK(message.find("too.big") != std::string::npos);
    CHECK(message.find("400") != std::string::npos);  // requested bytes
    CHECK(message.find("256") != std::string::npos);  // capacity
    CHECK(arena.used() == 128);                       // nothing was taken
  }

  TEST_CASE("arena: a counting arena measures what the same allocations take on a real one") {
    auto allocate = [](Arena& a) {
      a.alloc<float>(3, "a");
      a.alloc_zeroed<double>(100, "b");  // not written on a counting arena
      {
        Arena::Scope step(a);
        a.alloc<char>(5000, "scratch");  // released, but counted in the peak
      }
      a.alloc<int>(1, "c");
    };
    const std::size_t measured = Arena::measure("m", allocate);
    CHECK(measured == 64 + 832 + 5056);  // 64-byte rounding; the scratch peak dominates "c"
    Arena real("m", measured);
    allocate(real);  // fits exactly
    CHECK(real.peak() == measured);
    Arena counting = Arena::counting("c");
    CHECK(counting.is_counting());
    CHECK_FALSE(real.is_counting());
    counting.alloc<float>(std::size_t{1} << 40, "huge");  // any request fits; nothing is backed
    CHECK(counting.used() == (std::size_t{4} << 40));
  }

  TEST_CASE("views: compile-time shapes over arena memory - beyond Eigen's fixed-size limit") {
    Arena arena("views", 1 << 20);
    auto w = csro::alloc_mat_zeroed<256, 256>(arena, "w");  // 256 KiB: too big for Mat<256,256>
    static_assert(decltype(w)::RowsAtCompileTime == 256 && decltype(w)::ColsAtCompileTime == 256);
    static_assert(decltype(w)::IsRowMajor);
    CHECK(reinterpret_cast<std::uintptr_t>(w.data()) % 64 == 0);
    w(1, 2) = 3.0f;
    CHECK(w.data()[1 * 256 + 2] == 3.0f);  // row-major, the kernels' layout

    auto col = csro::alloc_mat<8, 1>(arena, "col");
    static_assert(decltype(col)::ColsAtCompileTime == 1);

    auto batch = csro::Batch<1024, 20>::alloc(arena, "batch");
    auto view = batch.view(300);
    CHECK(view.rows() == 300);
    static_assert(decltype(view)::ColsAtCompileTime == 20);
    view(299, 19) = 1.5f;
    CHECK(batch.row(299)[19] == 1.5f);

    csro::Vec<20> z = csro::Vec<20>::Zero();  // small values stay plain fixed-size Eigen objects
    CHECK(z.size() == 20);
  }

  TEST_CASE("views: a batch larger than its compile-time maximum is refused") {
    csro::test::FatalGuard guard;
    Arena arena("views", 1 << 16);
    auto batch = csro::Batch<16, 4>::alloc(arena, "b");
    CHECK_THROWS_AS(batch.view(17), csro::test::FatalError);
  }
}

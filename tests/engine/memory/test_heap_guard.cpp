#include <memory>
#include <vector>

#include <doctest/doctest.h>

#include "engine/memory/arena.hpp"
#include "tests/support/alloc_counter.hpp"

TEST_SUITE("unit") {
  TEST_CASE("heap guard: the counter fires on a deliberate allocation") {
    csro::test::AllocationCount count;
    auto p = std::make_unique<int>(7);
    CHECK(count.delta() >= 1);
    std::vector<float> v;
    const auto before = count.delta();
    v.resize(100);
    CHECK(count.delta() == before + 1);
    CHECK(*p == 7);
  }

  TEST_CASE("heap guard: arena allocations after set-up never touch the heap") {
    csro::Arena arena("guarded", 1 << 16);
    csro::test::AllocationCount count;
    for (int i = 0; i < 100; ++i) {
      csro::Arena::Scope s(arena);
      arena.alloc<float>(100, "scratch");
    }
    CHECK(count.delta() == 0);
  }
}

// Test-only heap guard: alloc_counter.cpp replaces the global operator new/delete with versions
// that count every allocation in the process (all threads). Tests first prove the counter fires
// on a deliberate allocation, then assert that a hot path makes none:
//
//   csro::test::AllocationCount count;   // snapshot
//   for (...) net.train_step(...);
//   CHECK(count.delta() == 0);
#pragma once

#include <cstdint>

namespace csro::test {

std::uint64_t allocations_so_far() noexcept;

class AllocationCount {
 public:
  AllocationCount() noexcept : start_(allocations_so_far()) {}
  std::uint64_t delta() const noexcept { return allocations_so_far() - start_; }

 private:
  std::uint64_t start_;
};

}  // namespace csro::test

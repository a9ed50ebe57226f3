// Arena: the memory model of every learner.
//
// A learner sizes one arena at set-up and carves everything from it: parameters, gradients, Adam
// moments, activations for the largest batch, scratch. Allocation is a bump of an offset, rounded
// to 64 bytes (a cache line, and one AVX-512 register). Scratch that lives for one step is taken
// after a mark and given back by releasing to it:
//
//   Arena arena("q-net", 8 << 20);                 // the only heap allocation
//   float* w = arena.alloc<float>(46 * 256, "q.w0"); // persistent
//   {
//     Arena::Scope step(arena);                      // mark
//     float* tmp = arena.alloc<float>(4096 * 256, "q.scratch");
//     ...
//   }                                                // released: tmp's bytes are reusable
//
// Overflow is a fatal error naming the allocation, the request and the budget; the arena never
// falls back to the heap, because a silent fallback hides a budget bug. Every allocation is
// recorded by name (a fixed table, so recording allocates nothing), which is what report() and
// the budget tests read. Under AddressSanitizer released bytes are poisoned.
//
// Measure, then allocate: an owner's size is not a formula kept beside its allocations but a dry
// run of the same allocation code on a counting arena, which hands out addresses it never backs
// (so the dry run must only allocate, never write) and records the peak:
//
//   Arena arena("learner", Arena::measure("learner", [&](Arena& a) { Parts p(a, cfg); }));
//   Parts parts(arena, cfg);                         // the same code, now on real memory
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace csro {

class Arena {
 public:
  static constexpr std::size_t kAlign = 64;
  static constexpr std::size_t kMaxRecords = 4096;

  struct Record {
    char name[48];
    std::size_t offset;
    std::size_t bytes;
  };
  struct Mark {
    std::size_t offset;
    std::size_t records;
  };
  // Releases to the mark taken at construction.
  class Scope {
   public:
    explicit Scope(Arena& arena) noexcept : arena_(arena), mark_(arena.mark()) {}
    ~Scope() { arena_.release(mark_); }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    Arena& arena_;
    Mark mark_;
  };

  Arena(std::string_view name, std::size_t capacity_bytes);
  // A counting arena: any request fits, nothing is backed, alloc_zeroed does not write.
  static Arena counting(std::string_view name);
  // The peak bytes `allocate(Arena&)` takes on a counting arena.
  template <class Allocate>
  static std::size_t measure(std::string_view name, Allocate&& allocate) {
    Arena counter = counting(name);
    allocate(counter);
    return counter.peak();
  }
  Arena(Arena&& other) noexcept;
  ~Arena();
  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;

  // 64-byte aligned, uninitialised storage for count objects of T (trivially destructible only).
  template <class T>
  T* alloc(std::size_t count, std::string_view what) {
    static_assert(alignof(T) <= kAlign);
    return static_cast<T*>(alloc_bytes(count * sizeof(T), what));
  }
  // The same, zero-filled.
  template <class T>
  T* alloc_zeroed(std::size_t count, std::string_view what) {
    return static_cast<T*>(alloc_bytes_zeroed(count * sizeof(T), what));
  }
  void* alloc_bytes(std::size_t bytes, std::string_view what);
  void* alloc_bytes_zeroed(std::size_t bytes, std::string_view what);

  Mark mark() const noexcept { return {offset_, record_count_}; }
  void release(Mark m) noexcept;

  std::size_t used() const noexcept { return offset_; }
  std::size_t peak() const noexcept { return peak_; }
  std::size_t capacity() const noexcept { return capacity_; }
  std::string_view name() const noexcept { return name_; }
  bool is_counting() const noexcept { return counting_; }
  std::size_t record_count() const noexcept { return record_count_; }
  const Record& record(std::size_t i) const noexcept { return records_[i]; }

  // Human-readable budget: capacity, used, peak, and the live allocations by name and size.
  std::string report() const;

 private:
  char name_[48];
  std::byte* base_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t offset_ = 0;
  std::size_t peak_ = 0;
  Record* records_ = nullptr;
  std::size_t record_count_ = 0;
  bool counting_ = false;
};

}  // namespace csro

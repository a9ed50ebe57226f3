#include "engine/memory/arena.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <new>

#include "engine/core/fatal.hpp"

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/asan_interface.h>
#define CSRO_POISON(p, n) ASAN_POISON_MEMORY_REGION(p, n)
#define CSRO_UNPOISON(p, n) ASAN_UNPOISON_MEMORY_REGION(p, n)
#else
#define CSRO_POISON(p, n) ((void)(p), (void)(n))
#define CSRO_UNPOISON(p, n) ((void)(p), (void)(n))
#endif

namespace csro {
namespace {

void copy_name(char (&dst)[48], std::string_view src) {
  const std::size_t n = std::min(src.size(), sizeof dst - 1);
  std::memcpy(dst, src.data(), n);
  dst[n] = '\0';
}

std::size_t round_up(std::size_t n) {
  return (n + Arena::kAlign - 1) & ~(Arena::kAlign - 1);
}

}  // namespace

Arena::Arena(std::string_view name, std::size_t capacity_bytes)
    : capacity_(round_up(capacity_bytes)) {
  copy_name(name_, name);
  if (capacity_ > 0) {
    base_ = static_cast<std::byte*>(std::aligned_alloc(kAlign, capacity_));
    if (!base_) fatal("arena '%s': cannot reserve %zu bytes", name_, capacity_);
    CSRO_POISON(base_, capacity_);
  }
  records_ = static_cast<Record*>(std::malloc(kMaxRecords * sizeof(Record)));
  if (!records_) fatal("arena '%s': cannot reserve its allocation table", name_);
}

// The counting arena's addresses start at a fake page (never mapped at 4 KiB on Linux), so a dry
// run that writes crashes at once instead of corrupting memory.
Arena Arena::counting(std::string_view name) {
  Arena a(name, 0);
  a.counting_ = true;
  a.capacity_ = std::size_t{1} << 48;
  a.base_ = reinterpret_cast<std::byte*>(std::uintptr_t{4096});
  return a;
}

Arena::Arena(Arena&& other) noexcept
    : base_(other.base_),
      capacity_(other.capacity_),
      offset_(other.offset_),
      peak_(other.peak_),
      records_(other.records_),
      record_count_(other.record_count_),
      counting_(other.counting_) {
  std::memcpy(name_, other.name_, sizeof name_);
  other.base_ = nullptr;
  other.records_ = nullptr;
  other.capacity_ = other.offset_ = other.peak_ = other.record_count_ = 0;
}

Arena::~Arena() {
  if (counting_) base_ = nullptr;
  if (base_) CSRO_UNPOISON(base_, capacity_);
  std::free(base_);
  std::free(records_);
}

void* Arena::alloc_bytes(std::size_t bytes, std::string_view what) {
  const std::size_t size = round_up(bytes);
  if (size > capacity_ - offset_) {
    const std::string w(what);
    fatal("arena '%s' overflow: allocation '%s' needs %zu bytes, %zu of %zu are in use (%zu free)",
          name_, w.c_str(), bytes, offset_, capacity_, capacity_ - offset_);
  }
  std::byte* p = base_ + offset_;
  if (!counting_) CSRO_UNPOISON(p, size);
  if (record_count_ < kMaxRecords) {
    Record& r = records_[record_count_++];
    copy_name(r.name, what);
    r.offset = offset_;
    r.bytes = bytes;
  }
  offset_ += size;
  peak_ = std::max(peak_, offset_);
  return p;
}

void* Arena::alloc_bytes_zeroed(std::size_t bytes, std::string_view what) {
  void* p = alloc_bytes(bytes, what);
  if (bytes && !counting_) std::memset(p, 0, bytes);
  return p;
}

void Arena::release(Mark m) noexcept {
  CSRO_ASSERT(m.offset <= offset_);
  if (!counting_) CSRO_POISON(base_ + m.offset, offset_ - m.offset);
  offset_ = m.offset;
  record_count_ = std::min(record_count_, m.records);
}

std::string Arena::report() const {
  auto mib = [](std::size_t b) {
    return std::to_string(static_cast<double>(b) / (1 << 20)).substr(0, 6);
  };
  std::string out = std::string("arena '") + name_ + "': capacity " + mib(capacity_) +
                    " MiB, used " + mib(offset_) + " MiB, peak " + mib(peak_) + " MiB\n";
  for (std::size_t i = 0; i < record_count_; ++i) {
    out += "  " + std::string(records_[i].name) + ": " + std::to_string(records_[i].bytes) +
           " B @ " + std::to_string(records_[i].offset) + "\n";
  }
  return out;
}

}  // namespace csro

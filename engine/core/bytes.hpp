// The one byte serialiser of the engine's binary files (checkpoint sections, network parameters,
// RNG states): arithmetic values and arrays of them, little-endian, field by field, so struct
// padding never reaches a file and the same state gives the same bytes.
//
//   ByteWriter w;  w.put<std::int64_t>(step);  w.put_array(std::span<const float>(p, n));
//   ByteReader r(w.bytes(), "run/latest.ckpt", "policy");
//   auto step = r.get<std::int64_t>();  r.get_array(std::span<float>(p, n));  r.finish();
//
// The reader is bounds-checked: running past the end, or leaving bytes unread at finish(), throws
// csro::Error naming the origin (file = origin, key = what) and the offsets.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace csro {

static_assert(std::endian::native == std::endian::little,
              "the binary files are little-endian; a big-endian port needs byte swaps here");

// Appends to a byte buffer it owns (or was handed, to append after what it holds).
class ByteWriter {
 public:
  ByteWriter() = default;
  explicit ByteWriter(std::vector<std::byte> start) : bytes_(std::move(start)) {}

  template <class T>
  void put(T value) {
    static_assert(std::is_arithmetic_v<T>, "serialise structs field by field");
    append(&value, sizeof(T));
  }
  template <class T>
  void put_array(std::span<const T> values) {
    static_assert(std::is_arithmetic_v<T>, "serialise structs field by field");
    append(values.data(), values.size_bytes());
  }
  void put_bytes(std::span<const std::byte> bytes) { append(bytes.data(), bytes.size()); }
  // Raw characters, no length (magic tags).
  void put_chars(std::string_view s) { append(s.data(), s.size()); }
  // A string as u32 length + bytes.
  void put_string(std::string_view s);

  std::span<const std::byte> bytes() const noexcept { return bytes_; }
  std::size_t size() const noexcept { return bytes_.size(); }
  void reserve(std::size_t n) { bytes_.reserve(n); }
  // Hands the buffer over (the writer is empty afterwards).
  std::vector<std::byte> release() && { return std::move(bytes_); }

 private:
  void append(const void* p, std::size_t n);
  std::vector<std::byte> bytes_;
};

// Reads back what a ByteWriter wrote, in the same order.
class ByteReader {
 public:
  // `origin` (a file) and `what` (a section, a network) name the bytes in errors.
  ByteReader(std::span<const std::byte> bytes, std::string origin, std::string what)
      : bytes_(bytes), origin_(std::move(origin)), what_(std::move(what)) {}

  template <class T>
  T get() {
    static_assert(std::is_arithmetic_v<T>, "serialise structs field by field");
    T value;
    take(&value, sizeof(T));
    return value;
  }
  template <class T>
  void get_array(std::span<T> out) {
    static_assert(std::is_arithmetic_v<T>, "serialise structs field by field");
    take(out.data(), out.size_bytes());
  }
  void get_bytes(std::span<std::byte> out) { take(out.data(), out.size()); }
  // The next n bytes in place (valid while the underlying bytes are).
  std::span<const std::byte> get_view(std::size_t n);
  // A string written by put_string; its length is checked against the bytes left before
  // anything is allocated for it.
  std::string get_string();

  // Throws "too short" unless n more bytes are there (check a whole block before changing state).
  void require(std::size_t n) const;
  std::size_t offset() const noexcept { return pos_; }
  std::size_t remaining() const noexcept { return bytes_.size() - pos_; }
  const std::string& origin() const noexcept { return origin_; }
  const std::string& what() const noexcept { return what_; }
  // Throws if bytes are left unread (the reader and the writer disagree on the layout).
  void finish() const;

 private:
  void take(void* out, std::size_t n);

  std::span<const std::byte> bytes_;
  std::size_t pos_ = 0;
  std::string origin_;
  std::string what_;
};

}  // namespace csro

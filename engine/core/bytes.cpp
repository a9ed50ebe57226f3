#include "engine/core/bytes.hpp"

#include <cstring>

#include <fmt/format.h>

#include "engine/core/error.hpp"

namespace csro {

// resize + memcpy: GCC 12 misreports vector<std::byte>::insert
void ByteWriter::append(const void* p, std::size_t n) {
  if (n == 0) return;
  const std::size_t at = bytes_.size();
  bytes_.resize(at + n);
  std::memcpy(bytes_.data() + at, p, n);
}

void ByteWriter::put_string(std::string_view s) {
  put(static_cast<std::uint32_t>(s.size()));
  append(s.data(), s.size());
}

void ByteReader::require(std::size_t n) const {
  if (n <= bytes_.size() - pos_) return;
  throw Error({.file = origin_,
               .key = what_,
               .expected = fmt::format("at least {} bytes", pos_ + n),
               .found = fmt::format("{}", bytes_.size()),
               .message = fmt::format("too short: reading {} bytes at offset {}", n, pos_)});
}

void ByteReader::take(void* out, std::size_t n) {
  require(n);
  if (n > 0) std::memcpy(out, bytes_.data() + pos_, n);
  pos_ += n;
}

std::span<const std::byte> ByteReader::get_view(std::size_t n) {
  require(n);
  const std::span<const std::byte> view = bytes_.subspan(pos_, n);
  pos_ += n;
  return view;
}

std::string ByteReader::get_string() {
  const auto n = get<std::uint32_t>();
  // the length comes from the file: a mis-laid one would ask for up to 4 GiB (found by
  // tests/fuzz, fuzz_checkpoint)
  require(n);
  std::string s(n, '\0');
  take(s.data(), n);
  return s;
}

void ByteReader::finish() const {
  if (pos_ == bytes_.size()) return;
  throw Error({.file = origin_,
               .key = what_,
               .expected = fmt::format("{} bytes", pos_),
               .found = fmt::format("{}", bytes_.size()),
               .message = fmt::format("{} bytes left unread: reader and writer disagree on the "
                                      "layout",
                                      bytes_.size() - pos_)});
}

}  // namespace csro

#include "engine/data/checkpoint.hpp"

#include <cerrno>
#include <cstdio>
#include <system_error>

#include <fmt/format.h>

#include "engine/core/atomic_file.hpp"
#include "engine/core/error.hpp"
#include "engine/core/fatal.hpp"
#include "engine/data/hash.hpp"

namespace csro {

namespace {

constexpr std::size_t kFixedHeader = 8 + 4 + 4 + 8;  // magic, version, count, total length
constexpr std::size_t kChecksumBytes = 8;

[[noreturn]] void fail(const std::string& origin, std::string message, std::string key = {},
                       std::string expected = {}, std::string found = {}, int exit_code = 2) {
  ErrorInfo info;
  info.file = origin;
  info.key = std::move(key);
  info.expected = std::move(expected);
  info.found = std::move(found);
  info.message = std::move(message);
  info.exit_code = exit_code;
  throw Error(std::move(info));
}

// appends raw bytes (resize + memcpy: GCC 12 misreports vector<std::byte>::insert)
void append_raw(std::vector<std::byte>& out, const void* p, std::size_t n) {
  if (n == 0) return;
  const std::size_t at = out.size();
  out.resize(at + n);
  std::memcpy(out.data() + at, p, n);
}

template <class T>
void append_pod(std::vector<std::byte>& out, T value) {
  append_raw(out, &value, sizeof(T));
}

template <class T>
T load_pod(const std::vector<std::byte>& image, std::size_t offset) {
  T value;
  std::memcpy(&value, image.data() + offset, sizeof(T));
  return value;
}

std::vector<std::byte> read_whole_file(const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    const int err = errno;
    if (err == ENOENT) fail(path.string(), "checkpoint file does not exist");
    fail(path.string(), std::string("cannot open checkpoint: ") + std::strerror(err), {}, {}, {},
         1);
  }
  // grow by blocks: the size on disk is only a hint (the file may be changing under us)
  std::vector<std::byte> image;
  for (;;) {
    const std::size_t at = image.size();
    image.resize(at + (1 << 16));
    const std::size_t n = std::fread(image.data() + at, 1, 1 << 16, f);
    image.resize(at + n);
    if (n < (1 << 16)) break;
  }
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) {
    fail(path.string(), "read error on checkpoint", {}, {}, {}, 1);
  }
  return image;
}

}  // namespace

// ---- SectionWriter ---------------------------------------------------------------------------

void SectionWriter::append(const void* p, std::size_t n) {
  append_raw(bytes_, p, n);
}

void SectionWriter::put_string(std::string_view s) {
  put(static_cast<std::uint32_t>(s.size()));
  append(s.data(), s.size());
}

// ---- CheckpointWriter ------------------------------------------------------------------------

CheckpointWriter::CheckpointWriter(std::string config_hash) : config_hash_(std::move(config_hash)) {
  if (config_hash_.size() > 0xffffffffull) fail("checkpoint", "config hash too long");
}

void CheckpointWriter::add(std::string_view name, std::span<const std::byte> payload) {
  if (name.empty() || name.size() > kCheckpointMaxName) {
    fail("checkpoint", "bad section name", std::string(name),
         fmt::format("1..{} bytes", kCheckpointMaxName), fmt::format("{} bytes", name.size()));
  }
  for (const Section& s : sections_) {
    if (s.name == name) fail("checkpoint", "duplicate section", std::string(name));
  }
  Section s{std::string(name), {}};
  append_raw(s.payload, payload.data(), payload.size());
  sections_.push_back(std::move(s));
}

std::vector<std::byte> CheckpointWriter::serialize() const {
  std::size_t total = kFixedHeader + 4 + config_hash_.size() + kChecksumBytes;
  for (const Section& s : sections_) total += 4 + s.name.size() + 8 + s.payload.size();

  std::vector<std::byte> out;
  out.reserve(total);
  append_raw(out, kCheckpointMagic, sizeof kCheckpointMagic);
  append_pod(out, kCheckpointVersion);
  append_pod(out, static_cast<std::uint32_t>(sections_.size()));
  append_pod(out, static_cast<std::uint64_t>(total));
  append_pod(out, static_cast<std::uint32_t>(config_hash_.size()));
  append_raw(out, config_hash_.data(), config_hash_.size());
  for (const Section& s : sections_) {
    append_pod(out, static_cast<std::uint32_t>(s.name.size()));
    append_raw(out, s.name.data(), s.name.size());
    append_pod(out, static_cast<std::uint64_t>(s.payload.size()));
    append_raw(out, s.payload.data(), s.payload.size());
  }
  append_pod(out, fnv1a64(out));
  CSRO_ASSERT(out.size() == total);
  return out;
}

void CheckpointWriter::write(const std::filesystem::path& path) const {
  const std::vector<std::byte> image = serialize();
  write_file_atomic(path,
                    std::string_view(reinterpret_cast<const char*>(image.data()), image.size()));
}

// ---- Checkpoint ------------------------------------------------------------------------------

Checkpoint Checkpoint::read(const std::filesystem::path& path,
                            std::string_view expected_config_hash) {
  return parse(read_whole_file(path), path.string(), expected_config_hash);
}

Checkpoint Checkpoint::parse(std::vector<std::byte> image, const std::string& origin,
                             std::string_view expected_config_hash) {
  const std::size_t size = image.size();
  // magic first: anything else is not ours, whatever its length
  if (size < sizeof kCheckpointMagic ||
      std::memcmp(image.data(), kCheckpointMagic, sizeof kCheckpointMagic) != 0) {
    if (size < sizeof kCheckpointMagic && size > 0 &&
        std::memcmp(image.data(), kCheckpointMagic, size) == 0) {
      fail(origin, "truncated", {}, fmt::format("at least {} bytes", kFixedHeader + 4 + 8),
           fmt::format("{}", size));
    }
    fail(origin, "not a CSRO checkpoint (bad magic)", {}, "file starting with \"CSROCKPT\"");
  }
  if (size < kFixedHeader) {
    fail(origin, "truncated", {}, fmt::format("at least {} bytes", kFixedHeader + 4 + 8),
         fmt::format("{}", size));
  }
  const auto version = load_pod<std::uint32_t>(image, 8);
  if (version != kCheckpointVersion) {
    fail(origin, "unsupported checkpoint format version", {},
         fmt::format("version {}", kCheckpointVersion), fmt::format("version {}", version));
  }
  const auto count = load_pod<std::uint32_t>(image, 12);
  const auto total = load_pod<std::uint64_t>(image, 16);
  if (size != total) {
    // a cut file and a damaged length field look alike; the checksum (over the file as it is)
    // tells whether the header alone is wrong
    const bool sum_ok =
        size >= kFixedHeader + kChecksumBytes &&
        load_pod<std::uint64_t>(image, size - kChecksumBytes) ==
            fnv1a64(std::span<const std::byte>(image.data(), size - kChecksumBytes));
    if (sum_ok)
      fail(origin,
           fmt::format("malformed header: it says {} bytes, the file has {} (its checksum matches)",
                       total, size));
    fail(origin,
         fmt::format(
             "{} or damaged: the header says {} bytes, the file has {}, and the checksum does "
             "not match",
             size < total ? "truncated" : "has trailing bytes", total, size));
  }
  if (total < kFixedHeader + 4 + kChecksumBytes) {
    fail(origin, fmt::format("malformed header: total length {} is below the minimum {}", total,
                             kFixedHeader + 4 + kChecksumBytes));
  }
  const std::size_t body = size - kChecksumBytes;
  const auto stored = load_pod<std::uint64_t>(image, body);
  const std::uint64_t computed = fnv1a64(std::span<const std::byte>(image.data(), body));
  if (stored != computed) {
    fail(origin, "checksum mismatch: file is corrupt", {}, fmt::format("FNV-1a {:016x}", computed),
         fmt::format("{:016x}", stored));
  }

  // the checksum holds, so a layout error below means a writer bug, not disk damage; still check
  std::size_t pos = kFixedHeader;
  auto need = [&](std::size_t n, const char* what) {
    if (n > body - pos) {
      fail(origin, fmt::format("malformed: {} at offset {} needs {} bytes, {} left", what, pos, n,
                               body - pos));
    }
  };
  Checkpoint c;
  c.origin_ = origin;
  c.version_ = version;
  need(4, "config hash length");
  const auto hash_len = load_pod<std::uint32_t>(image, pos);
  pos += 4;
  need(hash_len, "config hash");
  c.config_hash_.assign(reinterpret_cast<const char*>(image.data() + pos), hash_len);
  pos += hash_len;
  // the count comes from the file: each section takes at least 12 bytes (name and payload
  // lengths), so a count the body cannot hold is refused before reserve() asks for up to
  // 2^32 entries (found by tests/fuzz, fuzz_checkpoint)
  if (count > (body - pos) / 12) {
    fail(origin,
         fmt::format("malformed: {} sections cannot fit in the {} bytes left", count, body - pos));
  }
  c.entries_.reserve(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    need(4, "section name length");
    const auto name_len = load_pod<std::uint32_t>(image, pos);
    pos += 4;
    need(name_len, "section name");
    std::string name(reinterpret_cast<const char*>(image.data() + pos), name_len);
    pos += name_len;
    need(8, "section length");
    const auto payload = load_pod<std::uint64_t>(image, pos);
    pos += 8;
    need(payload, "section payload");
    c.entries_.push_back({std::move(name), pos, static_cast<std::size_t>(payload)});
    pos += payload;
  }
  if (pos != body) {
    fail(origin,
         fmt::format("malformed: {} unaccounted bytes after {} sections", body - pos, count));
  }
  if (!expected_config_hash.empty() && c.config_hash_ != expected_config_hash) {
    fail(origin,
         fmt::format("written by config hash {}, this run has {}", c.config_hash_,
                     expected_config_hash),
         "config_hash");
  }
  c.image_ = std::move(image);
  return c;
}

std::vector<std::string> Checkpoint::section_names() const {
  std::vector<std::string> names;
  names.reserve(entries_.size());
  for (const Entry& e : entries_) names.push_back(e.name);
  return names;
}

bool Checkpoint::has(std::string_view name) const noexcept {
  for (const Entry& e : entries_) {
    if (e.name == name) return true;
  }
  return false;
}

void Checkpoint::require(std::initializer_list<std::string_view> names) const {
  for (std::string_view n : names) (void)section(n);
}

std::span<const std::byte> Checkpoint::section(std::string_view name) const {
  for (const Entry& e : entries_) {
    if (e.name == name) return {image_.data() + e.offset, e.size};
  }
  fail(origin_, fmt::format("missing section '{}'", name), std::string(name));
}

SectionReader Checkpoint::reader(std::string_view name) const {
  return SectionReader(section(name), origin_, std::string(name));
}

// ---- SectionReader ---------------------------------------------------------------------------

void SectionReader::take(void* out, std::size_t n) {
  if (n > bytes_.size() - pos_) {
    fail(origin_, fmt::format("section too short: reading {} bytes at offset {}", n, pos_),
         section_, fmt::format("at least {} bytes", pos_ + n), fmt::format("{}", bytes_.size()));
  }
  if (n > 0) std::memcpy(out, bytes_.data() + pos_, n);
  pos_ += n;
}

std::string SectionReader::get_string() {
  const auto n = get<std::uint32_t>();
  // the length comes from the file: check it against the section before allocating, or a
  // mis-laid section asks for up to 4 GiB (found by tests/fuzz, fuzz_checkpoint)
  if (n > remaining()) take(nullptr, n);  // throws "section too short"
  std::string s(n, '\0');
  take(s.data(), n);
  return s;
}

void SectionReader::finish() const {
  if (pos_ != bytes_.size()) {
    fail(origin_,
         fmt::format("{} bytes left unread: reader and writer disagree on the layout",
                     bytes_.size() - pos_),
         section_, fmt::format("{} bytes", pos_), fmt::format("{}", bytes_.size()));
  }
}

}  // namespace csro

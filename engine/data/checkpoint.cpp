#include "engine/data/checkpoint.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <system_error>

#include <fmt/format.h>

#include "engine/core/atomic_file.hpp"
#include "engine/core/error.hpp"
#include "engine/core/fatal.hpp"
#include "engine/data/dataset_error.hpp"
#include "engine/data/hash.hpp"

namespace csro {

namespace {

constexpr std::size_t kFixedHeader = 8 + 4 + 4 + 8;  // magic, version, count, total length
constexpr std::size_t kChecksumBytes = 8;

// the checkpoint's argument order (message before key) over the data folder's one error form
[[noreturn]] void fail(const std::string& origin, std::string message, std::string key = {},
                       std::string expected = {}, std::string found = {}, int exit_code = 2) {
  throw_dataset_error(origin, std::move(key), std::move(message), std::move(expected),
                      std::move(found), exit_code);
}

// a u32 or u64 field of the fixed header or the trailing checksum
template <class T>
T field_at(std::span<const std::byte> image, std::size_t offset, const std::string& origin) {
  ByteReader r(image.subspan(offset, sizeof(T)), origin, "header");
  return r.get<T>();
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
  ByteWriter copy;
  copy.put_bytes(payload);
  sections_.push_back({std::string(name), std::move(copy).release()});
}

std::vector<std::byte> CheckpointWriter::serialize() const {
  std::size_t total = kFixedHeader + 4 + config_hash_.size() + kChecksumBytes;
  for (const Section& s : sections_) total += 4 + s.name.size() + 8 + s.payload.size();

  ByteWriter out;
  out.reserve(total);
  out.put_chars({kCheckpointMagic, sizeof kCheckpointMagic});
  out.put(kCheckpointVersion);
  out.put(static_cast<std::uint32_t>(sections_.size()));
  out.put(static_cast<std::uint64_t>(total));
  out.put_string(config_hash_);
  for (const Section& s : sections_) {
    out.put_string(s.name);
    out.put(static_cast<std::uint64_t>(s.payload.size()));
    out.put_bytes(s.payload);
  }
  out.put(fnv1a64(out.bytes()));
  CSRO_ASSERT(out.size() == total);
  return std::move(out).release();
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
  const auto version = field_at<std::uint32_t>(image, 8, origin);
  if (version != kCheckpointVersion) {
    fail(origin, "unsupported checkpoint format version", {},
         fmt::format("version {}", kCheckpointVersion), fmt::format("version {}", version));
  }
  const auto count = field_at<std::uint32_t>(image, 12, origin);
  const auto total = field_at<std::uint64_t>(image, 16, origin);
  if (size != total) {
    // a cut file and a damaged length field look alike; the checksum (over the file as it is)
    // tells whether the header alone is wrong
    const bool sum_ok =
        size >= kFixedHeader + kChecksumBytes &&
        field_at<std::uint64_t>(image, size - kChecksumBytes, origin) ==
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
  const auto stored = field_at<std::uint64_t>(image, body, origin);
  const std::uint64_t computed = fnv1a64(std::span<const std::byte>(image.data(), body));
  if (stored != computed) {
    fail(origin, "checksum mismatch: file is corrupt", {}, fmt::format("FNV-1a {:016x}", computed),
         fmt::format("{:016x}", stored));
  }

  // the checksum holds, so a layout error below means a writer bug, not disk damage; still check
  ByteReader r(std::span<const std::byte>(image).first(body), origin, "checkpoint layout");
  std::byte header[kFixedHeader];
  r.get_bytes(header);
  Checkpoint c;
  c.origin_ = origin;
  c.version_ = version;
  c.config_hash_ = r.get_string();
  // the count comes from the file: each section takes at least 12 bytes (name and payload
  // lengths), so a count the body cannot hold is refused before reserve() asks for up to
  // 2^32 entries (found by tests/fuzz, fuzz_checkpoint)
  if (count > r.remaining() / 12) {
    fail(origin, fmt::format("malformed: {} sections cannot fit in the {} bytes left", count,
                             r.remaining()));
  }
  c.entries_.reserve(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    std::string name = r.get_string();
    const auto payload = static_cast<std::size_t>(r.get<std::uint64_t>());
    const std::span<const std::byte> view = r.get_view(payload);
    c.entries_.push_back(
        {std::move(name), static_cast<std::size_t>(view.data() - image.data()), payload});
  }
  if (r.remaining() != 0) {
    fail(origin,
         fmt::format("malformed: {} unaccounted bytes after {} sections", r.remaining(), count));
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

}  // namespace csro

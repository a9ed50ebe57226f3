// Checkpoint container: the durable form of a learner's state.
//
// Layout (little-endian, no padding):
//
//   offset 0   magic "CSROCKPT"                      8 bytes
//          8   format version                        u32 (kCheckpointVersion)
//         12   section count                         u32
//         16   total file length in bytes            u64 (includes the checksum)
//         24   config hash: length u32, then bytes
//              per section: name length u32, name bytes, payload length u64, payload bytes
//   end - 8    FNV-1a 64 of every byte before it     u64
//
// The writer builds the whole file in memory and hands it to write_file_atomic (temporary name,
// fsync, rename), so a run killed at any moment leaves either the old checkpoint or the new one.
// The reader refuses, by path and reason, a file that is missing, not a checkpoint, of another
// format version, truncated, corrupt (checksum), from another config, or missing a section:
//
//   CheckpointWriter w(config_hash);
//   SectionWriter s;  s.put(step);  s.put_array(std::span<const float>(params, n));
//   w.add("policy", s.bytes());
//   w.write(run_dir / "checkpoints" / "latest.ckpt");
//
//   Checkpoint c = Checkpoint::read(path, config_hash);   // throws csro::Error
//   SectionReader r = c.reader("policy");                 // throws on a missing section
//   auto step = r.get<std::int64_t>();  r.get_array(std::span<float>(params, n));  r.finish();
//
// Sections hold bytes only; SectionWriter/SectionReader are core/bytes.hpp's ByteWriter/ByteReader,
// which serialise arithmetic values field by field (no struct padding in the file).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/bytes.hpp"

namespace csro {

inline constexpr char kCheckpointMagic[8] = {'C', 'S', 'R', 'O', 'C', 'K', 'P', 'T'};
inline constexpr std::uint32_t kCheckpointVersion = 1;
inline constexpr std::size_t kCheckpointMaxName = 255;

// A section's payload is written and read with the engine's one byte serialiser.
using SectionWriter = ByteWriter;
using SectionReader = ByteReader;

// Builds a checkpoint in memory; write() stores it atomically.
class CheckpointWriter {
 public:
  explicit CheckpointWriter(std::string config_hash);

  // Adds a section (copied). Names are 1..255 bytes and unique; a bad name throws csro::Error.
  void add(std::string_view name, std::span<const std::byte> payload);
  void add(std::string_view name, const SectionWriter& section) { add(name, section.bytes()); }

  // The complete file image (header, sections, checksum).
  std::vector<std::byte> serialize() const;
  // serialize() + write_file_atomic(path); throws csro::Error naming the path on I/O failure.
  void write(const std::filesystem::path& path) const;

 private:
  struct Section {
    std::string name;
    std::vector<std::byte> payload;
  };
  std::string config_hash_;
  std::vector<Section> sections_;
};

// A validated checkpoint held in memory.
class Checkpoint {
 public:
  // Reads and validates magic, version, length and checksum, then (when expected_config_hash is
  // not empty) the config hash. Throws csro::Error naming the path and the reason.
  static Checkpoint read(const std::filesystem::path& path,
                         std::string_view expected_config_hash = {});
  // The same from an in-memory image; `origin` names it in errors.
  static Checkpoint parse(std::vector<std::byte> image, const std::string& origin,
                          std::string_view expected_config_hash = {});

  const std::string& origin() const noexcept { return origin_; }
  const std::string& config_hash() const noexcept { return config_hash_; }
  std::uint32_t version() const noexcept { return version_; }
  std::vector<std::string> section_names() const;

  bool has(std::string_view name) const noexcept;
  // Throws "missing section 'name'" naming the path.
  void require(std::initializer_list<std::string_view> names) const;
  std::span<const std::byte> section(std::string_view name) const;
  SectionReader reader(std::string_view name) const;

 private:
  struct Entry {
    std::string name;
    std::size_t offset;
    std::size_t size;
  };
  Checkpoint() = default;

  std::string origin_;
  std::string config_hash_;
  std::uint32_t version_ = 0;
  std::vector<std::byte> image_;
  std::vector<Entry> entries_;
};

}  // namespace csro

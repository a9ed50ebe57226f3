#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

#include <doctest/doctest.h>

#include "engine/core/error.hpp"
#include "engine/data/checkpoint.hpp"
#include "engine/data/hash.hpp"
#include "tests/support/error_text.hpp"
#include "tests/support/temp_dir.hpp"

using csro::Checkpoint;
using csro::CheckpointWriter;
using csro::SectionWriter;
using csro::test::catch_error;

namespace {

// a small trainer-like state: a step counter, parameters, an RNG state, a name
CheckpointWriter sample_writer(const std::string& hash = "cfg-abc123") {
  CheckpointWriter w(hash);
  SectionWriter meta;
  meta.put<std::int64_t>(4200);
  meta.put<double>(0.25);
  meta.put_string("point_robot");
  w.add("meta", meta);
  std::vector<float> params(1000);
  for (std::size_t i = 0; i < params.size(); ++i) params[i] = 0.001f * static_cast<float>(i) - 0.3f;
  SectionWriter policy;
  policy.put_array(std::span<const float>(params));
  w.add("policy", policy);
  SectionWriter rng;
  rng.put<std::uint64_t>(0x0123456789abcdefull);
  rng.put<std::uint32_t>(3);
  w.add("rng", rng);
  w.add("empty", std::span<const std::byte>());
  return w;
}

std::vector<std::byte> to_vector(const std::string& s) {
  const auto* p = reinterpret_cast<const std::byte*>(s.data());
  return std::vector<std::byte>(p, p + s.size());
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("checkpoint: round trip of sections and values") {
    csro::test::TempDir dir("ckpt-roundtrip");
    const auto path = dir / "latest.ckpt";
    sample_writer().write(path);
    CHECK(dir.entries() == std::vector<std::string>{"latest.ckpt"});  // no temporary left behind

    const Checkpoint c = Checkpoint::read(path, "cfg-abc123");
    CHECK(c.config_hash() == "cfg-abc123");
    CHECK(c.version() == csro::kCheckpointVersion);
    CHECK(c.section_names() == std::vector<std::string>{"meta", "policy", "rng", "empty"});
    CHECK(c.has("policy"));
    CHECK_FALSE(c.has("critic"));
    CHECK(c.section("empty").empty());

    auto meta = c.reader("meta");
    CHECK(meta.get<std::int64_t>() == 4200);
    CHECK(meta.get<double>() == 0.25);
    CHECK(meta.get_string() == "point_robot");
    meta.finish();

    std::vector<float> params(1000);
    auto policy = c.reader("policy");
    policy.get_array(std::span<float>(params));
    policy.finish();
    for (std::size_t i = 0; i < params.size(); ++i) {
      REQUIRE(params[i] == 0.001f * static_cast<float>(i) - 0.3f);
    }
    auto rng = c.reader("rng");
    CHECK(rng.get<std::uint64_t>() == 0x0123456789abcdefull);
    CHECK(rng.get<std::uint32_t>() == 3u);
    CHECK(rng.remaining() == 0);
  }

  TEST_CASE("checkpoint: the same state gives the same bytes and the file holds exactly them") {
    csro::test::TempDir dir("ckpt-bytes");
    const auto image = sample_writer().serialize();
    CHECK(image == sample_writer().serialize());
    sample_writer().write(dir / "a.ckpt");
    CHECK(csro::sha256_file(dir / "a.ckpt") == csro::sha256_hex(image));
    CHECK(std::filesystem::file_size(dir / "a.ckpt") == image.size());
    // a different value changes the bytes
    CheckpointWriter other = sample_writer("cfg-abc124");
    CHECK(other.serialize() != image);
  }

  TEST_CASE("checkpoint: overwriting replaces the old file whole") {
    csro::test::TempDir dir("ckpt-overwrite");
    const auto path = dir / "latest.ckpt";
    sample_writer("first").write(path);
    CheckpointWriter w("second");
    SectionWriter s;
    s.put<std::int32_t>(7);
    w.add("policy", s);
    w.write(path);
    const Checkpoint c = Checkpoint::read(path, "second");
    CHECK(c.section_names() == std::vector<std::string>{"policy"});
    CHECK(c.reader("policy").get<std::int32_t>() == 7);
    CHECK(dir.entries() == std::vector<std::string>{"latest.ckpt"});
  }

  TEST_CASE("checkpoint: a flipped byte is refused as corrupt") {
    csro::test::TempDir dir("ckpt-corrupt");
    const auto path = dir / "c.ckpt";
    sample_writer().write(path);
    std::string bytes = csro::test::read_bytes(path);
    bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x10);  // inside 'policy'
    csro::test::write_bytes(path, bytes);
    const auto e = catch_error([&] { (void)Checkpoint::read(path); });
    CAPTURE(e.text);
    CHECK(e.thrown);
    CHECK(e.has(path.string()));
    CHECK(e.has("checksum mismatch: file is corrupt"));
  }

  TEST_CASE("checkpoint: every single-byte flip anywhere in the file is refused") {
    CheckpointWriter w("h");
    SectionWriter s;
    s.put<std::uint64_t>(99);
    s.put_string("abc");
    w.add("policy", s);
    const auto image = w.serialize();
    int refused = 0;
    for (std::size_t i = 0; i < image.size(); ++i) {
      for (unsigned bit : {0x01u, 0x80u}) {
        auto bad = image;
        bad[i] = static_cast<std::byte>(static_cast<unsigned>(bad[i]) ^ bit);
        const auto e = catch_error([&] { (void)Checkpoint::parse(bad, "mem", "h"); });
        CAPTURE(i);
        CHECK(e.thrown);
        refused += e.thrown ? 1 : 0;
      }
    }
    CHECK(refused == static_cast<int>(2 * image.size()));
    CHECK_NOTHROW((void)Checkpoint::parse(image, "mem", "h"));
  }

  TEST_CASE("checkpoint: a truncated file says how many bytes it expected") {
    csro::test::TempDir dir("ckpt-truncated");
    const auto path = dir / "c.ckpt";
    sample_writer().write(path);
    const std::string bytes = csro::test::read_bytes(path);
    csro::test::write_bytes(path, bytes.substr(0, bytes.size() - 10));
    const auto e = catch_error([&] { (void)Checkpoint::read(path); });
    CAPTURE(e.text);
    CHECK(e.has(path.string()));
    CHECK(e.has("truncated or damaged: the header says " + std::to_string(bytes.size()) +
                " bytes, the file has " + std::to_string(bytes.size() - 10)));
    // a bit flipped in the length field (byte 17) is not called truncated alone: the checksum fails
    std::string flipped = bytes;
    flipped[17] = static_cast<char>(flipped[17] ^ 0x01);
    const auto f = catch_error([&] { (void)Checkpoint::parse(to_vector(flipped), "mem"); });
    CAPTURE(f.text);
    CHECK(f.has("or damaged"));
    CHECK(f.has("the checksum does not match"));
    // every shorter prefix is refused too, the empty file and a bare magic included
    for (std::size_t n = 0; n < bytes.size(); n += 7) {
      const auto cut = to_vector(bytes.substr(0, n));
      CAPTURE(n);
      CHECK(catch_error([&] { (void)Checkpoint::parse(cut, "mem"); }).thrown);
    }
    // and so is a file with bytes appended
    const auto longer = to_vector(bytes + "x");
    CHECK(catch_error([&] { (void)Checkpoint::parse(longer, "mem"); }).has("trailing bytes"));
  }

  TEST_CASE("checkpoint: another config's checkpoint names both hashes") {
    csro::test::TempDir dir("ckpt-hash");
    const auto path = dir / "c.ckpt";
    sample_writer("aaaa1111").write(path);
    const auto e = catch_error([&] { (void)Checkpoint::read(path, "bbbb2222"); });
    CAPTURE(e.text);
    CHECK(e.has(path.string()));
    CHECK(e.has("written by config hash aaaa1111, this run has bbbb2222"));
    CHECK_NOTHROW((void)Checkpoint::read(path));  // no hash asked for: not checked
  }

  TEST_CASE("checkpoint: missing section - missing file - not a checkpoint - other version") {
    csro::test::TempDir dir("ckpt-misc");
    const auto path = dir / "c.ckpt";
    sample_writer().write(path);
    const Checkpoint c = Checkpoint::read(path);
    auto e = catch_error([&] { c.require({"meta", "critic"}); });
    CHECK(e.has("missing section 'critic'"));
    CHECK(e.has(path.string()));
    CHECK(catch_error([&] { (void)c.section("qf1"); }).has("missing section 'qf1'"));

    const auto missing = dir / "none.ckpt";
    e = catch_error([&] { (void)Checkpoint::read(missing); });
    CHECK(e.has(missing.string()));
    CHECK(e.has("does not exist"));

    csro::test::write_bytes(dir / "text.ckpt", "hello, this is not a checkpoint at all........");
    e = catch_error([&] { (void)Checkpoint::read(dir / "text.ckpt"); });
    CHECK(e.has("bad magic"));

    std::string bytes = csro::test::read_bytes(path);
    bytes[8] = 9;  // format version 9
    csro::test::write_bytes(path, bytes);
    e = catch_error([&] { (void)Checkpoint::read(path); });
    CAPTURE(e.text);
    CHECK(e.has("unsupported checkpoint format version"));
    CHECK(e.has("found version 9"));
  }

  TEST_CASE("checkpoint: section readers refuse to run past the end or leave bytes unread") {
    const auto image = sample_writer().serialize();
    const Checkpoint c = Checkpoint::parse(image, "mem.ckpt");
    auto rng = c.reader("rng");
    (void)rng.get<std::uint64_t>();
    const auto over = catch_error([&] { (void)rng.get<std::uint64_t>(); });
    CAPTURE(over.text);
    CHECK(over.has("'rng'"));
    CHECK(over.has("too short"));
    auto meta = c.reader("meta");
    (void)meta.get<std::int64_t>();
    const auto unread = catch_error([&] { meta.finish(); });
    CHECK(unread.has("left unread"));
  }

  TEST_CASE("checkpoint: bad section names are refused at write time") {
    CheckpointWriter w("h");
    w.add("policy", std::span<const std::byte>());
    CHECK(catch_error([&] { w.add("policy", std::span<const std::byte>()); }).has("duplicate"));
    CHECK(catch_error([&] { w.add("", std::span<const std::byte>()); }).has("bad section name"));
    CHECK(catch_error([&] { w.add(std::string(300, 'x'), std::span<const std::byte>()); }).thrown);
  }

  TEST_CASE("checkpoint: an unwritable destination is a clear error and leaves no file") {
    csro::test::TempDir dir("ckpt-unwritable");
    csro::test::write_bytes(dir / "plain-file", "x");
    const auto path = dir / "plain-file" / "c.ckpt";  // parent is a file: fails even as root
    const auto e = catch_error([&] { sample_writer().write(path); });
    CAPTURE(e.text);
    CHECK(e.thrown);
    CHECK(e.exit_code == 1);
    CHECK(e.has(path.string()));
    CHECK(dir.entries() == std::vector<std::string>{"plain-file"});
    if (::geteuid() != 0) {  // permissions do not bind root
      std::filesystem::create_directory(dir / "ro");
      ::chmod((dir / "ro").c_str(), 0500);
      CHECK(catch_error([&] { sample_writer().write(dir / "ro" / "c.ckpt"); }).exit_code == 1);
      CHECK(std::filesystem::is_empty(dir / "ro"));
      ::chmod((dir / "ro").c_str(), 0700);
    }
  }
}

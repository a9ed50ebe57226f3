#include "engine/data/dataset_seal.hpp"

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <span>
#include <string_view>
#include <unistd.h>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "engine/data/dataset_error.hpp"
#include "engine/data/hash.hpp"

namespace csro {

namespace {

constexpr std::string_view kSealMagic = "csro dataset seal 1\n";

// SHA-256 of the file's bytes from kDatasetSealBytes on, and its size; throws naming the file
std::pair<std::string, std::uint64_t> digest_after_seal(const std::string& file,
                                                        const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr)
    throw_dataset_error(file, {}, fmt::format("cannot open '{}': {}", path, std::strerror(errno)),
                        {}, {}, 1);
  Sha256 h;
  std::vector<std::byte> buf(1 << 16);
  std::uint64_t size = 0;
  for (;;) {
    const std::size_t n = std::fread(buf.data(), 1, buf.size(), f);
    const std::size_t skip =
        size >= kDatasetSealBytes ? 0 : std::min<std::size_t>(n, kDatasetSealBytes - size);
    h.update(std::span<const std::byte>(buf.data() + skip, n - skip));
    size += n;
    if (n < buf.size()) break;
  }
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) throw_dataset_error(file, {}, fmt::format("read error on '{}'", path), {}, {}, 1);
  return {to_hex(h.finish()), size};
}

std::string seal_text(const std::string& sha, std::uint64_t size) {
  return fmt::format("{}sha256 {}\nbytes {}\n", kSealMagic, sha, size);
}

}  // namespace

void write_dataset_seal(const std::string& file, const std::string& tmp) {
  const auto [sha, size] = digest_after_seal(file, tmp);
  std::string block = seal_text(sha, size);
  block.resize(kDatasetSealBytes, '\0');
  const int fd = ::open(tmp.c_str(), O_WRONLY);
  const bool ok =
      fd >= 0 && ::pwrite(fd, block.data(), block.size(), 0) == static_cast<ssize_t>(block.size());
  const int err = errno;
  if (fd >= 0) ::close(fd);
  if (!ok)
    throw_dataset_error(file, {}, fmt::format("cannot seal '{}': {}", tmp, std::strerror(err)), {},
                        {}, 1);
}

void check_dataset_seal(const std::string& file) {
  std::string head(kDatasetSealBytes, '\0');
  {
    std::FILE* f = std::fopen(file.c_str(), "rb");
    if (f == nullptr)
      throw_dataset_error(file, {}, fmt::format("cannot open: {}", std::strerror(errno)), {}, {},
                          1);
    head.resize(std::fread(head.data(), 1, head.size(), f));
    std::fclose(f);
  }
  const auto [sha, size] = digest_after_seal(file, file);
  if (head.size() < kDatasetSealBytes || head.compare(0, kSealMagic.size(), kSealMagic) != 0)
    throw_dataset_error(
        file, "seal",
        "no csro seal in the file's first 512 bytes: not a dataset csro wrote (format 2), or its "
        "start "
        "is damaged; collect this task again (remove the file)");
  const std::string want = seal_text(sha, size);
  if (head.compare(0, want.size(), want) != 0 ||
      head.find_first_not_of('\0', want.size()) != std::string::npos) {
    const std::string stored = head.substr(kSealMagic.size(), head.find('\0') - kSealMagic.size());
    throw_dataset_error(
        file, "seal",
        "the file's bytes do not match its seal (damaged or truncated after writing): collect "
        "this task "
        "again (remove the file)",
        want.substr(kSealMagic.size()), stored);
  }
}

}  // namespace csro

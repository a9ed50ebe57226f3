#include "engine/core/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <string>
#include <unistd.h>
#include <utility>

#include "engine/core/error.hpp"

namespace csro {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const char* what, int err) {
  ErrorInfo info;
  info.file = path.string();
  info.message = std::string("cannot write file (") + what + "): " + std::strerror(err);
  info.exit_code = 1;
  throw Error(std::move(info));
}

}  // namespace

std::filesystem::path temporary_name(const std::filesystem::path& path) {
  // unique per process and per call: two threads of a sweep may write the same file at once
  static std::atomic<unsigned long> counter{0};
  return path.string() + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

void commit_temporary(const std::filesystem::path& tmp, const std::filesystem::path& path) {
  // durable before visible: the data, then the name, then the directory entry
  const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    const int err = errno;
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.c_str());
    fail(path, "fsync", err);
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(path, "rename", err);
  }
  // make the rename itself durable; a failure here cannot un-write the file, so it is ignored
  std::filesystem::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void write_file_atomic(const std::filesystem::path& path, std::string_view bytes) {
  const std::string tmp = temporary_name(path).string();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(path, "create temporary", errno);

  // every exit after this point removes the temporary unless the rename happened
  auto abandon = [&](const char* what) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    fail(path, what, err);
  };
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      abandon("write");
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(path, "close", err);
  }
  commit_temporary(tmp, path);
}

int remove_stale_temporaries(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return 0;
  int removed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file(ec)) continue;
    const std::string name = entry.path().filename().string();
    const auto pos = name.rfind(".tmp");
    if (pos == std::string::npos || pos == 0) continue;
    const std::string rest = name.substr(pos + 4);
    const bool pid_suffix = rest.size() > 1 && rest[0] == '.' &&
                            rest.find_first_not_of("0123456789.", 1) == std::string::npos;
    if (!rest.empty() && !pid_suffix) continue;
    if (std::filesystem::remove(entry.path(), ec)) ++removed;
  }
  return removed;
}

}  // namespace csro

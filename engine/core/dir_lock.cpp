#include "engine/core/dir_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <system_error>

#include <fmt/format.h>

#include "engine/core/error.hpp"

namespace csro {
namespace {

// what the holder wrote ("pid 123: csro run x.toml"), or a note when it has not written yet
std::string read_holder(int fd) {
  char buf[512];
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string s = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  while (!s.empty() && (s.back() == '\n' || s.back() == '\0')) s.pop_back();
  return s.empty() ? std::string("a process that has not yet written its pid") : s;
}

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& what, int err) {
  throw Error({.file = file.string(), .message = fmt::format("{}: {}", what, std::strerror(err)), .exit_code = 1});
}

}  // namespace

DirLock::DirLock(const std::filesystem::path& dir, const std::string& purpose, Wait wait) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw Error({.file = dir.string(), .message = "cannot create the directory: " + ec.message(), .exit_code = 1});
  const std::filesystem::path file = dir / kFileName;
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0 && errno == EROFS) {
    // a read-only mount: flock needs no write access, and without a lock file nobody can be
    // writing here at all (a finished run is then only read back)
    fd_ = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0 && errno == ENOENT) return;
  }
  if (fd_ < 0) fail(file, "cannot open the directory's lock file", errno);
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    if (err != EWOULDBLOCK) {
      ::close(fd_);
      fail(file, "cannot lock", err);
    }
    const std::string holder = read_holder(fd_);
    if (wait == Wait::no) {
      ::close(fd_);
      throw Error({.file = dir.string(),
                   .message = fmt::format("the directory is in use by {} (its lock {}); wait for it to finish, "
                                          "pass --wait-lock to wait, or use another directory",
                                          holder, file.string()),
                   .exit_code = 1});
    }
    // the threads of one process (a sweep's runs sharing its collection) wait for each other quietly
    if (holder.rfind(fmt::format("pid {}:", ::getpid()), 0) != 0)
      std::fprintf(stderr, "csro: waiting for %s, which holds %s\n", holder.c_str(), file.c_str());
    int rc;
    while ((rc = ::flock(fd_, LOCK_EX)) != 0 && errno == EINTR) {
    }
    if (rc != 0) {
      const int e = errno;
      ::close(fd_);
      fail(file, "cannot lock", e);
    }
  }
  // ours now: record who holds it (best effort; the lock itself is what protects)
  const std::string me = fmt::format("pid {}: {}\n", ::getpid(), purpose);
  if (::ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t n = ::pwrite(fd_, me.data(), me.size(), 0);
  }
}

DirLock::~DirLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
}

}  // namespace csro

#include "engine/core/dir_lock.hpp"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <signal.h>
#include <string>
#include <sys/file.h>
#include <system_error>
#include <thread>
#include <unistd.h>

#include <fmt/format.h>

#include "engine/core/error.hpp"

namespace csro {
namespace {

bool process_alive(long pid) {
  return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
}

// what the holder wrote ("pid 123: csro run x.toml"). A holder that has just taken the lock writes
// its line within microseconds, over the last holder's: an empty file, or the line of a process
// that is gone, is read again for up to 100 ms.
std::string read_holder(int fd) {
  for (int attempt = 0; attempt < 50; ++attempt) {
    char buf[512];
    const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
    const std::string s = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
    long pid = 0;
    const auto end = s.find('\n');
    if (end != std::string::npos && std::sscanf(s.c_str(), "pid %ld:", &pid) == 1 &&
        process_alive(pid))
      return s.substr(0, end);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return "a process that has not written its pid";
}

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& what, int err) {
  throw Error({.file = file.string(),
               .message = fmt::format("{}: {}", what, std::strerror(err)),
               .exit_code = 1});
}

}  // namespace

DirLock::DirLock(const std::filesystem::path& dir, const std::string& purpose, Wait wait) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw Error({.file = dir.string(),
                 .message = "cannot create the directory: " + ec.message(),
                 .exit_code = 1});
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
                   .message = fmt::format(
                       "the directory is in use by {} (its lock {}); wait for it to finish, "
                       "pass --wait-lock to wait, or use another directory",
                       holder, file.string()),
                   .exit_code = 1});
    }
    // the threads of one process (a sweep's runs sharing its collection) wait for each other
    // quietly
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
  // written over the old holder's line, then cut to length: a reader never sees an empty file
  const std::string me = fmt::format("pid {}: {}\n", ::getpid(), purpose);
  if (::pwrite(fd_, me.data(), me.size(), 0) == static_cast<ssize_t>(me.size())) {
    [[maybe_unused]] const int rc = ::ftruncate(fd_, static_cast<off_t>(me.size()));
  }
}

DirLock::~DirLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
}

}  // namespace csro

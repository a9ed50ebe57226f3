#include "engine/core/text_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <system_error>

#include <fmt/format.h>

#include "engine/core/error.hpp"

namespace csro {

namespace fs = std::filesystem;

std::string read_text_file(const fs::path& path, std::size_t max_bytes, const std::string& what) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st))
    throw Error({.file = path.string(), .expected = what, .found = "no such file"});
  if (!fs::is_regular_file(st))
    throw Error({.file = path.string(),
                 .expected = what,
                 .found = fs::is_directory(st) ? "a directory" : "not a regular file"});
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec || size > max_bytes)
    throw Error({.file = path.string(),
                 .expected = fmt::format("{} of at most {} bytes", what, max_bytes),
                 .found = ec ? std::string("a file whose size cannot be read")
                             : fmt::format("{} bytes", size)});
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error({.file = path.string(),
                 .message = fmt::format("cannot open: {}", std::strerror(errno)),
                 .exit_code = 1});
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  // a file that shrank while being read is cut short; one that grew is read to its old size
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (in.bad())
    throw Error({.file = path.string(), .message = "cannot read the file", .exit_code = 1});
  return text;
}

}  // namespace csro

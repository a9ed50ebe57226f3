#include "engine/core/error.hpp"

#include <utility>

#include <fmt/format.h>

namespace csro {

std::string format_error(const ErrorInfo& info) {
  fmt::memory_buffer out;
  auto it = std::back_inserter(out);
  if (!info.file.empty()) {
    fmt::format_to(it, "{}", info.file);
    if (info.line > 0) fmt::format_to(it, ":{}", info.line);
    if (info.column > 0) fmt::format_to(it, ":{}", info.column);
    fmt::format_to(it, ": ");
  }
  if (!info.key.empty()) fmt::format_to(it, "'{}': ", info.key);
  const char* sep = "";
  if (!info.message.empty()) {
    fmt::format_to(it, "{}", info.message);
    sep = "; ";
  }
  if (!info.expected.empty()) {
    fmt::format_to(it, "{}expected {}", sep, info.expected);
    sep = ", ";
  }
  if (!info.found.empty()) fmt::format_to(it, "{}found {}", sep, info.found);
  return fmt::to_string(out);
}

Error::Error(ErrorInfo info) : std::runtime_error(format_error(info)), info_(std::move(info)) {}

}  // namespace csro

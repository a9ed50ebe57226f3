#include "engine/core/fatal.hpp"

#include <atomic>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>

namespace csro {
namespace {
std::atomic<FatalHandler> g_handler{nullptr};
}

void fatal(const char* fmt, ...) {
  char buffer[1024];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buffer, sizeof buffer, fmt, args);
  va_end(args);
  if (FatalHandler h = g_handler.load()) h(buffer);
  std::fprintf(stderr, "csro: fatal: %s\n", buffer);
  std::abort();
}

FatalHandler set_fatal_handler(FatalHandler handler) noexcept {
  return g_handler.exchange(handler);
}

}  // namespace csro

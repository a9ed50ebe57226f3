// Fatal errors: programming or budget bugs that must stop the process (arena overflow, a broken
// invariant). The handler is swappable so tests can turn a fatal error into an exception and
// assert on its message, the way Box2D's b2SetAssertFcn and MuJoCo's error guard do.
#pragma once

namespace csro {

using FatalHandler = void (*)(const char* message);

// Prints the message to stderr and aborts, unless a handler is installed; a handler must not
// return (it may throw).
[[noreturn]] void fatal(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
// Installs a handler (nullptr restores the default); returns the previous one.
FatalHandler set_fatal_handler(FatalHandler handler) noexcept;

}  // namespace csro

// Checks that stay on in every build type: the cost is a predictable branch.
#define CSRO_ASSERT(cond, ...)                                                  \
  do {                                                                          \
    if (__builtin_expect(!(cond), 0))                                           \
      ::csro::fatal("%s:%d: assertion '%s' failed", __FILE__, __LINE__, #cond); \
  } while (0)

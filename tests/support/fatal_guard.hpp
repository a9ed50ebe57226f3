// Turns csro::fatal() into a thrown FatalError for the scope of a test, so a test can assert that
// a fatal path fires and what it says (there are no death tests in doctest).
#pragma once

#include <stdexcept>
#include <string>

#include "engine/core/fatal.hpp"

namespace csro::test {

struct FatalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class FatalGuard {
 public:
  FatalGuard() noexcept : previous_(set_fatal_handler(&throw_it)) {}
  ~FatalGuard() { set_fatal_handler(previous_); }
  FatalGuard(const FatalGuard&) = delete;
  FatalGuard& operator=(const FatalGuard&) = delete;

 private:
  static void throw_it(const char* message) { throw FatalError(message); }
  FatalHandler previous_;
};

}  // namespace csro::test

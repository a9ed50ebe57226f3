// Runs f and returns the csro::Error it throws, so a test can check every part of the message.
#pragma once

#include <string>

#include <doctest/doctest.h>

#include "engine/core/error.hpp"

namespace csro::test {

struct CaughtError {
  bool thrown = false;
  std::string text;  // what()
  int exit_code = 0;
  bool has(const std::string& part) const { return text.find(part) != std::string::npos; }
};

template <class F>
CaughtError catch_error(F&& f) {
  CaughtError e;
  try {
    f();
  } catch (const csro::Error& err) {
    e.thrown = true;
    e.text = err.what();
    e.exit_code = err.exit_code();
  }
  return e;
}

}  // namespace csro::test

// The one form of every dataset and checkpoint error (internal to engine/data): the file (or
// "memory", "dataset builder"), the key, what was wrong, what was expected and found. Exit code 2
// is bad input, 1 an I/O failure.
#pragma once

#include <string>
#include <utility>

#include "engine/core/error.hpp"

namespace csro {

[[noreturn]] inline void throw_dataset_error(const std::string& file, std::string key,
                                             std::string message, std::string expected = {},
                                             std::string found = {}, int exit_code = 2) {
  ErrorInfo info;
  info.file = file;
  info.key = std::move(key);
  info.expected = std::move(expected);
  info.found = std::move(found);
  info.message = std::move(message);
  info.exit_code = exit_code;
  throw Error(std::move(info));
}

}  // namespace csro

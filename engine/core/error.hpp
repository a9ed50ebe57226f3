// The one error type of set-up edges (config, datasets, checkpoints, env construction, output
// paths). It carries where the problem is and what was expected, and main() prints it on one
// line and exits with `exit_code`. Hot paths never throw: they are noexcept with CSRO_ASSERT.
#pragma once

#include <stdexcept>
#include <string>

namespace csro {

struct ErrorInfo {
  std::string file;      // file the bad input came from ("" if none, e.g. a --set override)
  int line = 0;          // 1-based source line, 0 if unknown
  int column = 0;        // 1-based source column, 0 if unknown
  std::string key;       // config key, dataset field or checkpoint section
  std::string expected;  // the accepted form, e.g. "integer in [1, 64]"
  std::string found;     // what was there
  std::string message;   // free text when the fields above do not say it all
  int exit_code = 2;     // 2 = bad input / usage, 1 = runtime failure (I/O)
};

class Error : public std::runtime_error {
 public:
  explicit Error(ErrorInfo info);
  const ErrorInfo& info() const noexcept { return info_; }
  int exit_code() const noexcept { return info_.exit_code; }

 private:
  ErrorInfo info_;
};

// "file:line:col: key: expected E, found F (message)" with the empty parts left out.
std::string format_error(const ErrorInfo& info);

}  // namespace csro

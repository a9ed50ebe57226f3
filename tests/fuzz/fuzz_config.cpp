// libFuzzer target: csro::config::load_text (and parse_override on its '#set' lines).
// What counts as a finding: fuzz_entries.hpp; how to run it: tests/fuzz/README.md.
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  csro::fuzz::config_input({data, size});
  return 0;
}

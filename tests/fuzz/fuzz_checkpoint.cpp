// libFuzzer target: csro::Checkpoint::read / parse and SectionReader.
// What counts as a finding: fuzz_entries.hpp; how to run it: tests/fuzz/README.md.
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  csro::fuzz::checkpoint_input({data, size});
  return 0;
}

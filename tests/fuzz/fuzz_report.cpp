// libFuzzer target: the report's readers (results.json, progress.csv, eval.jsonl,
// trajectories.jsonl, latents.jsonl, collect.csv, profile.json), one picked by the first byte.
// What counts as a finding: fuzz_entries.hpp; how to run it: tests/fuzz/README.md.
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  csro::fuzz::report_input({data, size});
  return 0;
}

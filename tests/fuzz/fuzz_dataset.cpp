// libFuzzer target: csro::read_dataset_info and csro::load_dataset on one HDF5 file.
// What counts as a finding: fuzz_entries.hpp; how to run it: tests/fuzz/README.md.
//
// HDF5 1.10.8 (Debian's libhdf5, not instrumented) trusts the lengths in a file's object
// headers: inside H5Fopen a corrupt 10 KiB file can make it malloc 4 GiB or SIZE_MAX, and some
// corrupt files make it leak a few bytes (regressions/README.md). None of that is ours to fix,
// and in production it is harmless (glibc returns NULL or overcommits pages nobody touches, HDF5
// fails the open, the loader throws csro::Error in milliseconds), whereas ASan aborts on SIZE_MAX
// and takes seconds to poison the shadow of 4 GiB. So this target runs as a production process
// under a 2 GiB allocation cap would: a request over 2 GiB returns NULL (max_allocation_size_mb,
// allocator_may_return_null), and LeakSanitizer ignores allocations made inside libhdf5. Our own
// code still gets no slack: a std::bad_alloc escaping, memory actually used past -rss_limit_mb
// or a leak of our own allocations is a finding.
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/fuzz_entries.hpp"

extern "C" const char* __asan_default_options() {
  return "allocator_may_return_null=1:max_allocation_size_mb=2048";
}

extern "C" const char* __lsan_default_suppressions() {
  return "leak:libhdf5\n";
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  csro::fuzz::dataset_input({data, size});
  return 0;
}

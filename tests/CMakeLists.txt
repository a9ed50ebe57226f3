# One doctest executable; each TEST_SUITE becomes a CTest label (unit, property, integration,
# golden, slow), so `ctest -L property` or `ctest -LE slow` select by kind. `slow`, by
# `* doctest::test_suite("slow")`: the tests that repeat whole pipelines (kill-and-resume series,
# a quick config on 1 and 2 threads, whole sweeps); a few seconds each natively, minutes each
# under ASan, whose CI step leaves them out (the golden, end-to-end and bad-input runs still put
# every pipeline under ASan once).
find_package(doctest REQUIRED)
include(doctest)

file(GLOB_RECURSE CSRO_TEST_SOURCES CONFIGURE_DEPENDS *.cpp)
# tests/fuzz/ holds libFuzzer targets (each its own main), built only with CSRO_FUZZ
list(FILTER CSRO_TEST_SOURCES EXCLUDE REGEX "/tests/fuzz/")
add_executable(csro_tests ${CSRO_TEST_SOURCES})
csro_target_defaults(csro_tests)
target_link_libraries(csro_tests PRIVATE csro_app doctest::doctest)
target_compile_definitions(csro_tests PRIVATE
  CSRO_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CSRO_BINARY_DIR="${PROJECT_BINARY_DIR}"
  # the launcher of the MPI tests ("" in a build without MPI: they skip)
  CSRO_MPIEXEC="$<IF:${CSRO_HAVE_MPI},${MPIEXEC_EXECUTABLE},>")
doctest_discover_tests(csro_tests ADD_LABELS 1 WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
# the CLI and integration tests run the csro binary: build it first
add_dependencies(csro_tests csro)

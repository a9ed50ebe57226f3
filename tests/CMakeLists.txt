# One doctest executable; each TEST_SUITE becomes a CTest label (unit, property, integration,
# golden, slow), so `ctest -L property` or `ctest -LE slow` select by kind. `slow`, by
# `* doctest::test_suite("slow")`: the tests that repeat whole pipelines (kill-and-resume series,
# a quick config or a collection on 1 and 2 threads, whole sweeps); a few seconds each natively,
# minutes each under ASan, whose CI step leaves them out (the golden, end-to-end and bad-input
# runs still put every pipeline under ASan once).
find_package(doctest REQUIRED)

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
# one CTest test per case, labelled by its suite, rewritten whenever csro_tests is (why not
# doctest_discover_tests: discover_test_cases.cmake)
set(CSRO_TEST_CASES_FILE "${CMAKE_CURRENT_BINARY_DIR}/csro_tests_cases.cmake")
add_custom_command(OUTPUT "${CSRO_TEST_CASES_FILE}"
  COMMAND "${CMAKE_COMMAND}" -D "TEST_EXECUTABLE=$<TARGET_FILE:csro_tests>"
          -D "TEST_WORKING_DIR=${PROJECT_BINARY_DIR}" -D "CTEST_FILE=${CSRO_TEST_CASES_FILE}"
          -P "${CMAKE_CURRENT_SOURCE_DIR}/discover_test_cases.cmake"
  DEPENDS csro_tests "${CMAKE_CURRENT_SOURCE_DIR}/discover_test_cases.cmake"
  COMMENT "Listing the test cases of csro_tests for CTest"
  VERBATIM)
add_custom_target(csro_tests_cases ALL DEPENDS "${CSRO_TEST_CASES_FILE}")
# ctest reads the cases once the binary is built; before that, one test says so
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/csro_tests_include.cmake"
  "if(EXISTS [==[${CSRO_TEST_CASES_FILE}]==])\n"
  "  include([==[${CSRO_TEST_CASES_FILE}]==])\n"
  "else()\n"
  "  add_test(csro_tests_NOT_BUILT csro_tests_NOT_BUILT)\n"
  "endif()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
  "${CMAKE_CURRENT_BINARY_DIR}/csro_tests_include.cmake")
# the CLI and integration tests run the csro binary: build it first
add_dependencies(csro_tests csro)

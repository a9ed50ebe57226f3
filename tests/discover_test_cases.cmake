# Writes one CTest test per doctest case of TEST_EXECUTABLE into CTEST_FILE, labelled with the
# case's test suite. Run after every build of csro_tests (tests/CMakeLists.txt).
#
# Why not doctest_discover_tests (Debian's doctest 2.4.9): it reads the case list as a CMake list,
# so a name with ';' became two CTest tests whose filters matched no case, and each of them
# "passed" with nothing run; and it asked each case for its suite with an unescaped
# --test-case=NAME, so a name with ',' (a filter separator) got no label and `ctest -L unit`
# skipped it. Here one `--list-test-cases --reporters=xml` gives every name and suite at once.
cmake_minimum_required(VERSION 3.18)

execute_process(
  COMMAND "${TEST_EXECUTABLE}" --list-test-cases --reporters=xml
  OUTPUT_VARIABLE xml
  RESULT_VARIABLE rc
  WORKING_DIRECTORY "${TEST_WORKING_DIR}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${TEST_EXECUTABLE} --list-test-cases failed (${rc}):\n${xml}")
endif()

# CMake lists split at ';': park each as a control character no name contains, until written
string(ASCII 1 semicolon)
string(REPLACE ";" "${semicolon}" xml "${xml}")
string(REGEX MATCHALL "<TestCase name=\"[^\"]*\" testsuite=\"[^\"]*\"" cases "${xml}")

set(script "")
foreach(case IN LISTS cases)
  string(REGEX REPLACE "^<TestCase name=\"([^\"]*)\".*" "\\1" name "${case}")
  string(REGEX REPLACE ".* testsuite=\"([^\"]*)\"$" "\\1" suite "${case}")
  foreach(field name suite)  # the XML entities end in the parked ';' too
    string(REPLACE "&lt${semicolon}" "<" ${field} "${${field}}")
    string(REPLACE "&gt${semicolon}" ">" ${field} "${${field}}")
    string(REPLACE "&quot${semicolon}" "\"" ${field} "${${field}}")
    string(REPLACE "&apos${semicolon}" "'" ${field} "${${field}}")
    string(REPLACE "&amp${semicolon}" "&" ${field} "${${field}}")
    string(REPLACE "${semicolon}" ";" ${field} "${${field}}")
  endforeach()
  if(name MATCHES "]==]")
    message(FATAL_ERROR "test case name holds ']==]', which this script cannot quote: ${name}")
  endif()
  # in a doctest filter ',' separates patterns; '\,' is a literal comma
  string(REPLACE "," "\\," filter "${name}")
  string(APPEND script
    "add_test([==[${name}]==] [==[${TEST_EXECUTABLE}]==] [==[--test-case=${filter}]==])\n"
    "set_tests_properties([==[${name}]==] PROPERTIES WORKING_DIRECTORY [==[${TEST_WORKING_DIR}]==]"
    " LABELS [==[${suite}]==]"
    # a filter that matched no case would exit 0 having run nothing: fail it instead
    " FAIL_REGULAR_EXPRESSION [==[\\[doctest\\] test cases: *0 \\|]==])\n")
endforeach()

if(NOT cases)
  message(FATAL_ERROR "${TEST_EXECUTABLE} listed no test cases:\n${xml}")
endif()
file(WRITE "${CTEST_FILE}.tmp" "${script}")
file(RENAME "${CTEST_FILE}.tmp" "${CTEST_FILE}")

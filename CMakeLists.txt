cmake_minimum_required(VERSION 3.24)
project(csro VERSION 0.1.0 LANGUAGES C CXX)

# ---- options -------------------------------------------------------------------------------
option(CSRO_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (CI turns this on)" OFF)
option(CSRO_SANITIZE "Build every target with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(CSRO_BUILD_TESTS "Build the doctest suite" ON)
option(CSRO_BUILD_PERF "Build the benchmarks in perf/" ON)
option(CSRO_FUZZ "Build the libFuzzer targets of tests/fuzz/ (clang only)" OFF)
# The MuJoCo 2.2.2 reference backend (envs/mujoco/): on when Debian's libmujoco-dev is found.
set(CSRO_WITH_MUJOCO "auto" CACHE STRING "MuJoCo reference backend: auto (on when found) | ON | OFF")
set_property(CACHE CSRO_WITH_MUJOCO PROPERTY STRINGS auto ON OFF)
set(CSRO_SIMD "auto" CACHE STRING "Kernel variants to compile: auto (avx2 + avx512) | avx512 | avx2 | none (ref only)")
set_property(CACHE CSRO_SIMD PROPERTY STRINGS auto avx512 avx2 none)
if(NOT CSRO_SIMD MATCHES "^(auto|avx512|avx2|none)$")
  message(FATAL_ERROR "CSRO_SIMD must be one of auto|avx512|avx2|none, got '${CSRO_SIMD}'")
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Sanitizers go on *every* target (our libraries, tests and tools alike): mixing instrumented and
# uninstrumented code hides container-overflow and ODR problems.
if(CSRO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Determinism: FMA contraction is the one value-changing transform compilers apply by default,
# and whether it fires depends on the target. We turn it off everywhere and write every fused
# multiply-add explicitly (std::fma in the reference kernels, _mm*_fmadd_ps in the SIMD ones), so
# each kernel variant computes the same bits (see kernels/README.md).
add_compile_options(-ffp-contract=off -fno-fast-math)

# ---- dependencies (all from Debian packages, see setup.sh) -----------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(box2d REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle)  # SHA-256 (engine/data/hash)
find_package(Threads REQUIRED)
# Debian's mujocoConfig.cmake names /usr/include/libqhull_r/ (a package it does not depend on)
# as an include path, which CMake refuses; so the header and library are found directly.
set(CSRO_HAVE_MUJOCO 0)
if(NOT CSRO_WITH_MUJOCO STREQUAL "OFF")
  find_path(CSRO_MUJOCO_INCLUDE mujoco/mujoco.h)
  find_library(CSRO_MUJOCO_LIBRARY NAMES mujoco mujoco2.2.2)
  if(CSRO_MUJOCO_INCLUDE AND CSRO_MUJOCO_LIBRARY)
    set(CSRO_HAVE_MUJOCO 1)
    add_library(csro_mujoco INTERFACE)
    target_include_directories(csro_mujoco SYSTEM INTERFACE ${CSRO_MUJOCO_INCLUDE})
    target_link_libraries(csro_mujoco INTERFACE ${CSRO_MUJOCO_LIBRARY})
  elseif(CSRO_WITH_MUJOCO STREQUAL "ON")
    message(FATAL_ERROR "CSRO_WITH_MUJOCO=ON but mujoco/mujoco.h or libmujoco was not found (apt install libmujoco-dev)")
  endif()
endif()
message(STATUS "csro: MuJoCo reference backend ${CSRO_HAVE_MUJOCO} (CSRO_WITH_MUJOCO=${CSRO_WITH_MUJOCO})")
# Open MPI (engine/dist/): collection and sweeps over the ranks of `mpirun -np N csro ...`.
set(CSRO_WITH_MPI "auto" CACHE STRING "MPI scale-out: auto (on when Open MPI is found) | ON | OFF")
set_property(CACHE CSRO_WITH_MPI PROPERTY STRINGS auto ON OFF)
set(CSRO_HAVE_MPI 0)
if(NOT CSRO_WITH_MPI STREQUAL "OFF")
  find_package(MPI COMPONENTS C QUIET)
  if(MPI_C_FOUND)
    set(CSRO_HAVE_MPI 1)
  elseif(CSRO_WITH_MPI STREQUAL "ON")
    message(FATAL_ERROR "CSRO_WITH_MPI=ON but MPI was not found (apt install libopenmpi-dev openmpi-bin)")
  endif()
endif()
message(STATUS "csro: MPI ${CSRO_HAVE_MPI} (CSRO_WITH_MPI=${CSRO_WITH_MPI}; mpiexec: ${MPIEXEC_EXECUTABLE})")

# Warnings for our own targets only; third-party headers come in as SYSTEM includes.
add_library(csro_warnings INTERFACE)
target_compile_options(csro_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wimplicit-fallthrough -Wvla -Wno-psabi
  # designated initializers that leave defaulted members out are the idiom for ErrorInfo
  -Wno-missing-field-initializers)

# Helper: every project target gets the warnings, the root include path and, on request, -Werror.
function(csro_target_defaults target)
  target_link_libraries(${target} PRIVATE csro_warnings)
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
  if(CSRO_WARNINGS_AS_ERRORS)
    set_target_properties(${target} PROPERTIES COMPILE_WARNING_AS_ERROR ON)
  endif()
endfunction()

# ---- rooms -----------------------------------------------------------------------------------
add_subdirectory(kernels)
add_subdirectory(engine)
add_subdirectory(envs)

add_executable(csro engine/app/main.cpp)
csro_target_defaults(csro)
target_link_libraries(csro PRIVATE csro_app)

if(CSRO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CSRO_BUILD_PERF)
  add_subdirectory(perf)
endif()

# Fuzzing (tests/fuzz/README.md): libFuzzer exists only in clang. The libraries the targets link
# get coverage instrumentation plus ASan + UBSan; the targets themselves link -fsanitize=fuzzer.
# The kernels' ISA object libraries (csro_kernels_avx2/avx512) are left alone: no parser reaches
# them, and uninstrumented they keep kernels/check_isa_objects.cmake's strict form (no static
# initialisers at all) meaningful.
if(CSRO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CSRO_FUZZ=ON needs clang (libFuzzer), got ${CMAKE_CXX_COMPILER_ID}: "
                        "configure with CC=clang-14 CXX=clang++-14 (or use .ci/fuzz)")
  endif()
  set(CSRO_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  foreach(lib csro_kernels csro_engine)
    target_compile_options(${lib} PRIVATE ${CSRO_FUZZ_FLAGS})
    # whatever links them (the targets, or csro itself) needs the sanitizer runtimes
    target_link_options(${lib} INTERFACE -fsanitize=address,undefined)
  endforeach()
  add_subdirectory(tests/fuzz)
endif()

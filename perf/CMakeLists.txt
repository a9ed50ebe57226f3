# csro_bench: the benchmark executable (not part of ctest; run build/perf/csro_bench, see README.md).
#
# It measures our kernels per variant against an FMA peak it measures itself, and our nets'
# train steps against a plain-Eigen baseline and, when libtorch is installed
# (./setup.sh --with-torch), against libtorch, all in the same run.
option(CSRO_PERF_NATIVE "Compile the Eigen baseline with -march=native (it vectorises at compile time)" ON)

find_package(OpenMP QUIET COMPONENTS CXX)

add_executable(csro_bench
  main.cpp harness.cpp machine.cpp peak.cpp peak_scalar.cpp bench_kernels.cpp bench_nets.cpp
  bench_trainer.cpp ours_nets.cpp eigen_nets.cpp bench_envs.cpp bench_physics.cpp bench_profile.cpp)
csro_target_defaults(csro_bench)
target_link_libraries(csro_bench PRIVATE csro_engine csro_envs nlohmann_json::nlohmann_json Threads::Threads
  ${CMAKE_DL_LIBS})  # machine.cpp asks the dynamic linker which BLAS provides sgemm_ (dlsym, dladdr)
target_compile_definitions(csro_bench PRIVATE CSRO_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
# the perf binary is always warning-clean, whatever CSRO_WARNINGS_AS_ERRORS says
set_target_properties(csro_bench PROPERTIES COMPILE_WARNING_AS_ERROR ON)

# one FMA peak loop per ISA, each in its own TU with that ISA's flags (run only where CPUID allows)
if(CSRO_SIMD STREQUAL "auto" OR CSRO_SIMD STREQUAL "avx2" OR CSRO_SIMD STREQUAL "avx512")
  target_sources(csro_bench PRIVATE peak_avx2.cpp)
  set_source_files_properties(peak_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
endif()
if(CSRO_SIMD STREQUAL "auto" OR CSRO_SIMD STREQUAL "avx512")
  target_sources(csro_bench PRIVATE peak_avx512.cpp)
  set_source_files_properties(peak_avx512.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mavx512vl;-mavx512dq;-mavx512bw;-mavx2;-mfma")
endif()

# the Eigen baseline: fair means Eigen gets the machine's vector width and its OpenMP threading
if(CSRO_PERF_NATIVE)
  # GCC 12's AVX-512 headers trip -Wuninitialized on their own _mm512_undefined_* (GCC PR 105593)
  set_source_files_properties(eigen_nets.cpp PROPERTIES
    COMPILE_OPTIONS "-march=native;-Wno-uninitialized;-Wno-maybe-uninitialized")
endif()
if(OpenMP_CXX_FOUND)
  target_link_libraries(csro_bench PRIVATE OpenMP::OpenMP_CXX)
  target_compile_definitions(csro_bench PRIVATE CSRO_PERF_HAVE_OPENMP=1)
endif()

# libtorch (optional, perf only): Debian's libtorch-dev ships
# /usr/lib/x86_64-linux-gnu/cmake/Torch/TorchConfig.cmake, found on the default prefix path.
find_package(Torch QUIET)
if(Torch_FOUND)
  message(STATUS "csro_bench: libtorch found, compiling the torch comparison")
  target_sources(csro_bench PRIVATE torch_nets.cpp)
  target_compile_definitions(csro_bench PRIVATE CSRO_PERF_HAVE_TORCH=1)
  # torch's headers are not ours to keep warning-free
  target_include_directories(csro_bench SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
  target_link_libraries(csro_bench PRIVATE ${TORCH_LIBRARIES})
else()
  message(STATUS "csro_bench: libtorch not found (./setup.sh --with-torch), no torch comparison")
endif()

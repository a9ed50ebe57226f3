# csro_kernels: pure functions on raw spans, one scalar reference per kernel plus AVX2+FMA and
# AVX-512 variants. Each variant lives in its own folder and only those TUs get ISA flags, so the
# library (and everything that links it) still runs on a CPU without them; dispatch.cpp picks the
# variant at start-up from CPUID.
file(GLOB CSRO_KERNELS_REF CONFIGURE_DEPENDS ref/*.cpp)
add_library(csro_kernels STATIC dispatch.cpp ${CSRO_KERNELS_REF})
csro_target_defaults(csro_kernels)

if(CSRO_SIMD STREQUAL "auto" OR CSRO_SIMD STREQUAL "avx2" OR CSRO_SIMD STREQUAL "avx512")
  file(GLOB CSRO_KERNELS_AVX2 CONFIGURE_DEPENDS x86/avx2/*.cpp)
  set_source_files_properties(${CSRO_KERNELS_AVX2} PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  target_sources(csro_kernels PRIVATE ${CSRO_KERNELS_AVX2})
  target_compile_definitions(csro_kernels PUBLIC CSRO_HAVE_AVX2=1)
endif()
if(CSRO_SIMD STREQUAL "auto" OR CSRO_SIMD STREQUAL "avx512")
  file(GLOB CSRO_KERNELS_AVX512 CONFIGURE_DEPENDS x86/avx512/*.cpp)
  set_source_files_properties(${CSRO_KERNELS_AVX512} PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mavx512vl;-mavx512dq;-mavx512bw;-mavx2;-mfma")
  target_sources(csro_kernels PRIVATE ${CSRO_KERNELS_AVX512})
  target_compile_definitions(csro_kernels PUBLIC CSRO_HAVE_AVX512=1)
endif()

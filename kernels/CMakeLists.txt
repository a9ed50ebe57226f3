# csro_kernels: pure functions on raw spans, one scalar reference per kernel plus AVX2+FMA and
# AVX-512 variants. Each variant is an object library of its own, and only those TUs get ISA flags,
# so the library (and everything that links it) still runs on a CPU without them; dispatch.cpp
# picks the variant at start-up from CPUID. After every build, check_isa_objects.cmake proves that
# no code of an ISA's objects can run before that (kernels/README.md "Run-time dispatch").
file(GLOB CSRO_KERNELS_REF CONFIGURE_DEPENDS ref/*.cpp)
add_library(csro_kernels STATIC dispatch.cpp ${CSRO_KERNELS_REF})
csro_target_defaults(csro_kernels)

function(csro_kernel_variant variant have_macro)
  file(GLOB sources CONFIGURE_DEPENDS x86/${variant}/*.cpp)
  set(objects csro_kernels_${variant})
  add_library(${objects} OBJECT ${sources})
  csro_target_defaults(${objects})
  target_compile_options(${objects} PRIVATE ${ARGN})
  target_compile_definitions(${objects} PRIVATE ${have_macro}=1)
  target_sources(csro_kernels PRIVATE $<TARGET_OBJECTS:${objects}>)
  target_compile_definitions(csro_kernels PUBLIC ${have_macro}=1)
  add_custom_command(TARGET csro_kernels POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DOBJDUMP=${CMAKE_OBJDUMP} -DTAG=${variant}
            -DSANITIZE=${CSRO_SANITIZE} "-DOBJECTS=$<TARGET_OBJECTS:${objects}>"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_isa_objects.cmake
    COMMENT "Checking that no ${variant} code runs before dispatch" VERBATIM)
endfunction()

if(CSRO_SIMD MATCHES "^(auto|avx2|avx512)$")
  csro_kernel_variant(avx2 CSRO_HAVE_AVX2 -mavx2 -mfma)
endif()
if(CSRO_SIMD MATCHES "^(auto|avx512)$")
  csro_kernel_variant(avx512 CSRO_HAVE_AVX512 -mavx512f -mavx512vl -mavx512dq -mavx512bw -mavx2 -mfma)
endif()

# Build-time proof that an ISA's object files cannot run before dispatch has chosen that ISA
# (kernels/README.md "Run-time dispatch"). Run by kernels/CMakeLists.txt on every build:
#   cmake -DNM=nm -DOBJDUMP=objdump -DTAG=avx2 -DSANITIZE=OFF -DOBJECTS=a.o;b.o -P this-file
# Two rules, checked on each object:
#  1. Every code symbol it exports (nm types T, W, i: strong, weak/COMDAT, ifunc) has TAG in its
#     mangled name. A weak inline function or template instantiated without the ISA's namespace
#     (a std:: helper, an Eigen template, a shared header's inline) would otherwise be one copy
#     among equals, and the linker may keep this ISA's copy for every caller in the program.
#  2. It has no static initialisers or finalisers (.init_array, .fini_array, ...): they run at load
#     and exit time
#     on any CPU. Under the sanitizers the compiler adds its own module constructor (it registers
#     globals with ASan); that code is checked to use no vector instruction instead.
foreach(var NM OBJDUMP TAG OBJECTS)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "check_isa_objects.cmake: -D${var}=... is required")
  endif()
endforeach()

set(failures "")
foreach(obj IN LISTS OBJECTS)
  execute_process(COMMAND ${NM} --defined-only --extern-only --format=posix ${obj}
                  OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "check_isa_objects.cmake: '${NM}' failed on ${obj}")
  endif()
  string(REPLACE "\n" ";" symbols "${symbols}")
  foreach(line IN LISTS symbols)
    if(line MATCHES "^([^ ]+) ([TWi]) ")
      set(symbol "${CMAKE_MATCH_1}")
      if(NOT symbol MATCHES "${TAG}")
        string(APPEND failures "\n  ${obj}: exports code symbol '${symbol}' outside the ${TAG} namespace")
      endif()
    endif()
  endforeach()

  execute_process(COMMAND ${OBJDUMP} -h ${obj} OUTPUT_VARIABLE sections RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "check_isa_objects.cmake: '${OBJDUMP} -h' failed on ${obj}")
  endif()
  if(sections MATCHES "\\.(init_array|ctors|preinit_array|fini_array|dtors)")
    if(NOT SANITIZE)
      string(APPEND failures "\n  ${obj}: has a static initialiser (section .${CMAKE_MATCH_1})")
    else()
      # the sanitizer's module constructors are the local functions named _sub_I_* (and _sub_D_*)
      execute_process(COMMAND ${OBJDUMP} -d --no-show-raw-insn ${obj}
                      OUTPUT_VARIABLE code RESULT_VARIABLE rc)
      string(REGEX MATCHALL "<_sub_[ID]_[^>]*>:\n([^\n]+\n)*" ctors "${code}")
      foreach(ctor IN LISTS ctors)
        if(ctor MATCHES "\t(v[a-z0-9]+|[a-z0-9]+ +[^\n]*%[yz]mm|[a-z0-9]+ +[^\n]*%k[0-7])")
          string(APPEND failures "\n  ${obj}: its sanitizer constructor uses '${CMAKE_MATCH_1}'")
        endif()
      endforeach()
    endif()
  endif()
endforeach()

if(failures)
  message(FATAL_ERROR "csro_kernels: ISA code could run before dispatch:${failures}\n"
                      "Keep ISA TUs' exported code inside a namespace or name carrying '${TAG}' "
                      "(simd.hpp's inline ABI namespace, or an anonymous namespace), and give them "
                      "no static initialisers.")
endif()

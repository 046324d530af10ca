# Project-wide helpers: warning flags for our own targets, sanitizers, test registration.

set(RTGS_WARNINGS -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local> $<$<COMPILE_LANGUAGE:CXX>:-Wnon-virtual-dtor>)
if(RTGS_WERROR)
  list(APPEND RTGS_WARNINGS -Werror)
endif()

if(RTGS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RTGS_FUZZ=ON needs clang (libFuzzer): configure with "
                        "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++, or use scripts/fuzz.sh")
  endif()
  # Coverage instrumentation for every library; the fuzz_* programs add -fsanitize=fuzzer (main).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(RTGS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# rtgs_target_defaults(<target>): warnings on our own code only.
function(rtgs_target_defaults tgt)
  target_compile_options(${tgt} PRIVATE ${RTGS_WARNINGS})
endfunction()

# rtgs_add_library(<name> SOURCES ... [DEPS ...] [PUBLIC_DIR dir])
function(rtgs_add_library name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} ${A_SOURCES})
  rtgs_public_headers(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${name} PUBLIC ${A_DEPS} PRIVATE ${A_PRIVATE_DEPS})
  rtgs_target_defaults(${name})
  rtgs_export(${name})
endfunction()

# rtgs_public_headers(<target> PUBLIC|INTERFACE <dir>): <dir> on the include path in the build
# tree, its contents installed under include/ (the SDK, cmake/RtgsInstall.cmake).
function(rtgs_public_headers tgt scope dir)
  target_include_directories(${tgt} ${scope} $<BUILD_INTERFACE:${dir}> $<INSTALL_INTERFACE:include>)
  set_property(GLOBAL APPEND PROPERTY RTGS_HEADER_DIRS ${dir})
endfunction()

# rtgs_export(<target>...): part of the installed SDK (the rtgs-vp CMake package).
function(rtgs_export)
  set_property(GLOBAL APPEND PROPERTY RTGS_EXPORT_TARGETS ${ARGN})
endfunction()

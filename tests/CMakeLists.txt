# Test suite. Labels: unit, golden, platform, e2e, slow (the default run, scripts/test.sh,
# excludes slow). Each Catch2 test case becomes its own CTest test (its own process, so
# every SystemC test elaborates a fresh simulation). Tag a test case [slow] to move it
# under the slow label.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(rtgs_catch_main STATIC support/catch_main.cpp)
target_link_libraries(rtgs_catch_main PUBLIC Catch2::Catch2)
add_library(rtgs_sc_catch_main STATIC support/sc_catch_main.cpp)
target_link_libraries(rtgs_sc_catch_main PUBLIC Catch2::Catch2 SystemC::systemc rtgs_common)

set(RTGS_TEST_ENV "SC_COPYRIGHT_MESSAGE=DISABLE;RTGS_SOURCE_DIR=${PROJECT_SOURCE_DIR};RTGS_BINARY_DIR=${PROJECT_BINARY_DIR}")

# rtgs_add_catch_test(<exe> [SYSTEMC] LABEL <label> SOURCES ... DEPS ...); SYSTEMC: links
# SystemC, whose main() calls sc_main().
function(rtgs_add_catch_test name)
  cmake_parse_arguments(A "SYSTEMC" "LABEL" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  if(A_SYSTEMC)
    target_link_libraries(${name} PRIVATE rtgs_sc_catch_main ${A_DEPS})
  else()
    target_link_libraries(${name} PRIVATE rtgs_catch_main ${A_DEPS})
  endif()
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  rtgs_target_defaults(${name})
  catch_discover_tests(${name} TEST_SPEC "~[slow]" TEST_PREFIX "${A_LABEL}: "
    PROPERTIES LABELS ${A_LABEL} ENVIRONMENT "${RTGS_TEST_ENV}" TIMEOUT 600
    DISCOVERY_TIMEOUT 60)
  catch_discover_tests(${name} TEST_SPEC "[slow]" TEST_PREFIX "slow: "
    PROPERTIES LABELS "slow;${A_LABEL}" ENVIRONMENT "${RTGS_TEST_ENV}" TIMEOUT 3600
    DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB RTGS_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
rtgs_add_catch_test(rtgs_unit_tests LABEL unit SOURCES ${RTGS_UNIT_TESTS} DEPS rtgs_common)

file(GLOB RTGS_GOLDEN_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/golden/*.cpp)
if(RTGS_GOLDEN_TESTS)
  rtgs_add_catch_test(rtgs_golden_tests LABEL golden SOURCES ${RTGS_GOLDEN_TESTS} DEPS rtgs_golden)
endif()

file(GLOB RTGS_TIMING_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/timing/*.cpp)
if(RTGS_TIMING_TESTS AND TARGET rtgs_timing)
  rtgs_add_catch_test(rtgs_timing_tests LABEL unit SOURCES ${RTGS_TIMING_TESTS} DEPS rtgs_timing)
endif()

file(GLOB RTGS_DATASET_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dataset/*.cpp)
if(RTGS_DATASET_TESTS AND TARGET rtgs_dataset)
  rtgs_add_catch_test(rtgs_dataset_tests LABEL unit SOURCES ${RTGS_DATASET_TESTS} DEPS rtgs_dataset)
endif()

file(GLOB RTGS_SLAM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/slam/*.cpp)
if(RTGS_SLAM_TESTS AND TARGET rtgs_slam)
  rtgs_add_catch_test(rtgs_slam_tests LABEL unit SOURCES ${RTGS_SLAM_TESTS} DEPS rtgs_slam)
endif()

file(GLOB RTGS_PLATFORM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/platform/*.cpp)
list(APPEND RTGS_PLATFORM_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/platform/blocks_c.c)  # rtgs_blocks.h as C99
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/platform/blocks_c.c PROPERTIES COMPILE_OPTIONS "-std=c99")
rtgs_add_catch_test(rtgs_platform_tests SYSTEMC LABEL platform SOURCES ${RTGS_PLATFORM_TESTS} DEPS rtgs_platform rtgs_soc rtgs_firmware rtgs_driver)

# The fuzzing inputs kept in the tree (tests/fuzz), replayed through the fuzz targets' checks.
if(TARGET rtgs_dataset)
  rtgs_add_catch_test(rtgs_fuzz_regression_tests LABEL unit SOURCES fuzz/test_fuzz_regressions.cpp
    DEPS rtgs_golden rtgs_dataset rtgs_common)
  target_include_directories(rtgs_fuzz_regression_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz ${PROJECT_SOURCE_DIR}/soc/app)
  target_compile_definitions(rtgs_fuzz_regression_tests PRIVATE RTGS_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz")
endif()

# End-to-end tests drive the rtgs-vp binary as a user would.
add_subdirectory(e2e)

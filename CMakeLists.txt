cmake_minimum_required(VERSION 3.19)
project(rtgs-vp VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "SystemC/TLM-2.0 virtual platform of the RTGS 3DGS-SLAM accelerator")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(RTGS_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(RTGS_WERROR "Treat warnings in our own code as errors" OFF)
option(RTGS_BUILD_TESTS "Build the test suite" ON)
option(RTGS_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(RTGS_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only; adds ASan + UBSan)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RtgsTargets)

# ---- dependencies ---------------------------------------------------------------
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCVModules REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)  # the timeline's .json.gz (zlib1g-dev)
# SystemC: Accellera's CMake package (scripts/ build it from source into build/_deps/systemc;
# point CMAKE_PREFIX_PATH or SYSTEMC_HOME at your own install to use that instead).
if(DEFINED ENV{SYSTEMC_HOME})
  list(APPEND CMAKE_PREFIX_PATH $ENV{SYSTEMC_HOME})
endif()
find_package(SystemCLanguage CONFIG REQUIRED)
get_target_property(_sc_loc SystemC::systemc LOCATION)
get_filename_component(RTGS_SYSTEMC_LIBDIR "${_sc_loc}" DIRECTORY)
# lib/ of the build tree holds librtgs_imgcodecs.so (loaded on first use); the install tree's too.
set(CMAKE_BUILD_RPATH "${RTGS_SYSTEMC_LIBDIR};${PROJECT_BINARY_DIR}/lib")
set(CMAKE_INSTALL_RPATH "${RTGS_SYSTEMC_LIBDIR};$ORIGIN/../lib")
message(STATUS "rtgs-vp: SystemC ${SystemCLanguage_VERSION} from ${RTGS_SYSTEMC_LIBDIR}")

# ---- libraries and binaries ---------------------------------------------------------
add_subdirectory(common)     # rtgs_common: version, configuration schema, logging (no SystemC)
add_subdirectory(golden)     # rtgs_golden: the 3DGS maths / golden model (no SystemC)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/timing/CMakeLists.txt)
  add_subdirectory(timing)   # rtgs_timing: cycle models of the RTGS units (no SystemC)
endif()
add_subdirectory(host)       # rtgs_driver: the host driver (C, OS-independent)
add_subdirectory(platform)   # rtgs_platform: memory system, interconnect, registers, SM stand-in
add_subdirectory(modules)    # rtgs_mod_*: the RTGS units
add_subdirectory(firmware)   # rtgs_firmware: SM stand-in kernels
add_subdirectory(soc)        # rtgs_soc + rtgs-vp: the SoC top level and the binary

include(RtgsExamples)        # rtgs-demo-client / rtgs-demo-inprocess from examples/client
include(RtgsInstall)         # the SDK: cmake --install -> CMake package, pkg-config, headers

if(RTGS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(RTGS_FUZZ)
  add_subdirectory(tests/fuzz)  # fuzz_ply, fuzz_config, fuzz_tum, fuzz_replica, fuzz_cli (scripts/fuzz.sh)
endif()

if(RTGS_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()

# rtgs_platform: the SoC around the accelerator (memory system, interconnect, registers,
# SM stand-in, simulation bootstrap) and the rtgs-vp binary.
file(GLOB RTGS_PLATFORM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rtgs_add_library(rtgs_platform
  SOURCES ${RTGS_PLATFORM_SOURCES}
  DEPS rtgs_common rtgs_golden SystemC::systemc)

add_executable(rtgs-vp app/main.cpp)
target_link_libraries(rtgs-vp PRIVATE rtgs_platform rtgs_golden rtgs_common CLI11::CLI11 rtgs::opencv)
rtgs_target_defaults(rtgs-vp)
set_target_properties(rtgs-vp PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

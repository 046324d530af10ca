# rtgs_firmware: kernels the SM stand-in runs (protocol, preprocessing, sorting, pruning).
file(GLOB RTGS_FIRMWARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rtgs_add_library(rtgs_firmware SOURCES ${RTGS_FIRMWARE_SOURCES} DEPS rtgs_platform rtgs_golden)

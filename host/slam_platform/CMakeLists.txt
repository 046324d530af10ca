# rtgs_slam_platform: the SLAM application's backend on the virtual platform. Host software:
# it reaches the device only through the driver, the registers and the modelled memory, so it
# links no RTGS unit (rtgs_mod_*) library; tests/e2e/boundary_check.sh checks its includes.
file(GLOB RTGS_SLAM_PLATFORM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rtgs_add_library(rtgs_slam_platform
  SOURCES ${RTGS_SLAM_PLATFORM_SOURCES}
  DEPS rtgs_slam rtgs_platform rtgs_firmware rtgs_driver)

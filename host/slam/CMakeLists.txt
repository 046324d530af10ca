# rtgs_slam: the MonoGS-style RGB-D SLAM application core (backend-agnostic loop, the
# functional golden backend, RTGS adaptive pruning and dynamic downsampling). No SystemC.
file(GLOB RTGS_SLAM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rtgs_add_library(rtgs_slam
  SOURCES ${RTGS_SLAM_SOURCES}
  DEPS rtgs_golden rtgs_dataset rtgs_common)
target_compile_options(rtgs_slam PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3>)

# rtgs_golden: the 3DGS maths (preprocess, sort, forward, backward, pose gradient, losses,
# Adam, PLY I/O). SystemC-free; used by the modules, the firmware and the tests.
file(GLOB RTGS_GOLDEN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rtgs_add_library(rtgs_golden
  SOURCES ${RTGS_GOLDEN_SOURCES}
  DEPS Eigen3::Eigen Threads::Threads)
target_compile_options(rtgs_golden PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3>)

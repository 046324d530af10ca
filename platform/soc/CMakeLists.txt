# rtgs_soc: the SoC top level wiring platform models and RTGS units; the run commands.
set(RTGS_SOC_SOURCES src/soc.cpp src/tracer.cpp src/selftest.cpp src/render_run.cpp)
if(TARGET rtgs_slam)
  list(APPEND RTGS_SOC_SOURCES src/slam_run.cpp)
endif()
rtgs_add_library(rtgs_soc SOURCES ${RTGS_SOC_SOURCES}
  DEPS rtgs_platform rtgs_mod_controller rtgs_mod_accelerator rtgs_firmware rtgs_driver)
if(TARGET rtgs_slam)
  target_link_libraries(rtgs_soc PUBLIC rtgs_slam PRIVATE rtgs_slam_platform rtgs_dataset rtgs::opencv)
  target_compile_definitions(rtgs_soc PUBLIC RTGS_HAVE_SLAM=1)
endif()

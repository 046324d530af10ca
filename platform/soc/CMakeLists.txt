# rtgs_soc: the SoC top level wiring platform models and RTGS units.
rtgs_add_library(rtgs_soc SOURCES src/soc.cpp src/tracer.cpp src/selftest.cpp src/render_run.cpp
  DEPS rtgs_platform rtgs_mod_controller rtgs_mod_accelerator rtgs_firmware rtgs_driver)

# rtgs_timing: SystemC-free, pure timing models of the RTGS units (RE subtile, WSU, subtile
# scheduler, GMU / atomics, Stage Buffer, PE array, pose unit, iteration roll-up, energy,
# the authors' analytic estimate). The SystemC unit modules call these functions.
rtgs_add_library(rtgs_timing
  SOURCES
    src/analytic.cpp
    src/energy.cpp
    src/gmu.cpp
    src/iteration_model.cpp
    src/pe_model.cpp
    src/pose_model.cpp
    src/re_model.cpp
    src/scheduler.cpp
    src/stage_buffer.cpp
    src/wsu.cpp
  DEPS rtgs_common)

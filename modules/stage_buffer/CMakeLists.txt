rtgs_add_library(rtgs_mod_stage_buffer SOURCES src/stage_buffer.cpp DEPS rtgs_platform)

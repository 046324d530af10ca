rtgs_add_library(rtgs_mod_controller SOURCES src/controller.cpp DEPS rtgs_platform)

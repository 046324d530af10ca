rtgs_add_library(rtgs_mod_gmu SOURCES src/gmu.cpp DEPS rtgs_mod_fabric)

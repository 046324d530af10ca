rtgs_add_library(rtgs_mod_pose_unit SOURCES src/pose_unit.cpp DEPS rtgs_mod_fabric)

# One folder per RTGS unit; each builds its own library rtgs_mod_<unit>.
add_subdirectory(controller)
add_subdirectory(rendering_engine)
add_subdirectory(wsu)
add_subdirectory(gmu)
add_subdirectory(stage_buffer)
add_subdirectory(preprocessing_engine)
add_subdirectory(pose_unit)
add_subdirectory(accelerator)

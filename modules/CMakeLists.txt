# One folder per RTGS unit; each builds its own library rtgs_mod_<unit>.
add_subdirectory(controller)

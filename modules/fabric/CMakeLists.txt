# Shared pieces of the unit graph: the bounded FIFO channel and the per-iteration work the
# units read (header-only).
add_library(rtgs_mod_fabric INTERFACE)
rtgs_public_headers(rtgs_mod_fabric INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
rtgs_export(rtgs_mod_fabric)
target_link_libraries(rtgs_mod_fabric INTERFACE rtgs_platform rtgs_timing)

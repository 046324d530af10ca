# rtgs_platform: the generic virtual-platform infrastructure around the accelerator (memory
# system, interconnect, registers, SM stand-in, simulation bootstrap); the SoC that assembles it
# with the RTGS units, and the rtgs-vp binary, are in soc/.
# The memory/register map: one YAML source -> generated C header (driver + platform) and docs page.
add_executable(rtgs-regmap-gen regmap/regmap_gen.cpp)
target_link_libraries(rtgs-regmap-gen PRIVATE yaml-cpp fmt::fmt)
rtgs_target_defaults(rtgs-regmap-gen)
set(RTGS_GEN_DIR ${PROJECT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${RTGS_GEN_DIR}/rtgs)
add_custom_command(
  OUTPUT ${RTGS_GEN_DIR}/rtgs/rtgs_regs.h ${RTGS_GEN_DIR}/register-map.md
  COMMAND rtgs-regmap-gen ${CMAKE_CURRENT_SOURCE_DIR}/regmap/memory_map.yaml
          ${RTGS_GEN_DIR}/rtgs/rtgs_regs.h ${RTGS_GEN_DIR}/register-map.md
  DEPENDS rtgs-regmap-gen ${CMAKE_CURRENT_SOURCE_DIR}/regmap/memory_map.yaml
  COMMENT "Generating rtgs_regs.h and register-map.md from memory_map.yaml")
# The shared-memory block layouts: one YAML source -> generated C header (C and C++ agree by
# construction: the firmware's structs static_assert every field against it) and docs page.
add_executable(rtgs-blocks-gen regmap/blocks_gen.cpp)
target_link_libraries(rtgs-blocks-gen PRIVATE yaml-cpp fmt::fmt)
rtgs_target_defaults(rtgs-blocks-gen)
add_custom_command(
  OUTPUT ${RTGS_GEN_DIR}/rtgs/rtgs_blocks.h ${RTGS_GEN_DIR}/block-layouts.md
  COMMAND rtgs-blocks-gen ${CMAKE_CURRENT_SOURCE_DIR}/regmap/blocks.yaml
          ${RTGS_GEN_DIR}/rtgs/rtgs_blocks.h ${RTGS_GEN_DIR}/block-layouts.md
  DEPENDS rtgs-blocks-gen ${CMAKE_CURRENT_SOURCE_DIR}/regmap/blocks.yaml
  COMMENT "Generating rtgs_blocks.h and block-layouts.md from blocks.yaml")
add_custom_target(rtgs_regmap_gen DEPENDS ${RTGS_GEN_DIR}/rtgs/rtgs_regs.h ${RTGS_GEN_DIR}/rtgs/rtgs_blocks.h)
add_library(rtgs_regmap INTERFACE)
rtgs_public_headers(rtgs_regmap INTERFACE ${RTGS_GEN_DIR})
add_dependencies(rtgs_regmap rtgs_regmap_gen)
rtgs_export(rtgs_regmap)

file(GLOB RTGS_PLATFORM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rtgs_add_library(rtgs_platform
  SOURCES ${RTGS_PLATFORM_SOURCES}
  DEPS rtgs_common rtgs_regmap rtgs_driver SystemC::systemc
  PRIVATE_DEPS ZLIB::ZLIB)  # the timeline's .json.gz
add_dependencies(rtgs_platform rtgs_regmap_gen)


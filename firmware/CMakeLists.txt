# rtgs_firmware: kernels the SM stand-in runs (protocol, preprocessing, sorting, pruning).
file(GLOB RTGS_FIRMWARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rtgs_add_library(rtgs_firmware SOURCES ${RTGS_FIRMWARE_SOURCES} DEPS rtgs_platform rtgs_golden)
target_link_libraries(rtgs_firmware PRIVATE ${CMAKE_DL_LIBS})  # firmware plug-ins (plugin.cpp)

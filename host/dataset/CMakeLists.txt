# rtgs_dataset: TUM RGB-D / Replica loaders, the built-in synthetic scene, ATE evaluation.
file(GLOB RTGS_DATASET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rtgs_add_library(rtgs_dataset
  SOURCES ${RTGS_DATASET_SOURCES}
  DEPS rtgs_golden rtgs_common
  PRIVATE_DEPS rtgs::opencv fmt::fmt ${CMAKE_DL_LIBS})
# librtgs_imgcodecs.so: OpenCV's image codecs, loaded on first use (imgio.hpp); in lib/ of the
# build and install trees, found through the executables' RUNPATH.
add_library(rtgs_imgcodecs SHARED plugin/imgcodecs_plugin.cpp)
target_link_libraries(rtgs_imgcodecs PRIVATE rtgs::opencv rtgs::opencv_imgcodecs)
set_target_properties(rtgs_imgcodecs PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib
                      CXX_VISIBILITY_PRESET hidden)
rtgs_target_defaults(rtgs_imgcodecs)
add_dependencies(rtgs_dataset rtgs_imgcodecs)
target_compile_options(rtgs_dataset PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3>)

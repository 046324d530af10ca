# rtgs_dataset: TUM RGB-D / Replica loaders, the built-in synthetic scene, ATE evaluation.
file(GLOB RTGS_DATASET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
rtgs_add_library(rtgs_dataset
  SOURCES ${RTGS_DATASET_SOURCES}
  DEPS rtgs_golden rtgs_common
  PRIVATE_DEPS rtgs::opencv fmt::fmt)
target_compile_options(rtgs_dataset PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3>)

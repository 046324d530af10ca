configure_file(include/rtgs/common/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/rtgs/common/version.hpp @ONLY)
rtgs_add_library(rtgs_common
  SOURCES src/config.cpp src/host_profile.cpp src/log.cpp
  DEPS spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS yaml-cpp)
rtgs_public_headers(rtgs_common PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/include)

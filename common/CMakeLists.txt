configure_file(include/rtgs/common/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/rtgs/common/version.hpp @ONLY)
# The git commit the binaries were built from (rtgs/common/git_commit.hpp), refreshed every build.
add_custom_target(rtgs_git_commit ALL
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/include/rtgs/common/git_commit.hpp
          -P ${PROJECT_SOURCE_DIR}/cmake/GitCommit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/include/rtgs/common/git_commit.hpp
  COMMENT "" VERBATIM)
rtgs_add_library(rtgs_common
  SOURCES src/config.cpp src/host_profile.cpp src/log.cpp
  DEPS spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS yaml-cpp)
rtgs_public_headers(rtgs_common PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/include)
add_dependencies(rtgs_common rtgs_git_commit)

# rtgs_driver: the host driver (C, OS-independent; talks to the device through rtgs_port).
add_library(rtgs_driver src/rtgs_driver.c)
set_target_properties(rtgs_driver PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
rtgs_public_headers(rtgs_driver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rtgs_driver PUBLIC rtgs_regmap)
rtgs_target_defaults(rtgs_driver)
rtgs_export(rtgs_driver)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dataset/CMakeLists.txt)
  add_subdirectory(dataset)  # rtgs_dataset: TUM/Replica loaders, built-in scene, evaluation
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/slam/CMakeLists.txt)
  add_subdirectory(slam)     # rtgs_slam: the MonoGS-style SLAM application (backend-agnostic)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/slam_platform/CMakeLists.txt AND TARGET rtgs_slam)
  add_subdirectory(slam_platform)  # rtgs_slam_platform: the SLAM backend on the virtual platform (driver + memory only)
endif()

# rtgs_client: the driver's port over the `rtgs-vp serve` socket (C99 + POSIX, no SystemC).
add_library(rtgs_client src/rtgs_client.c)
set_target_properties(rtgs_client PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_link_libraries(rtgs_client PUBLIC rtgs_driver)
rtgs_target_defaults(rtgs_client)
rtgs_export(rtgs_client)

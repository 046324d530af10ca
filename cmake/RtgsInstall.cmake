# The installable SDK: `cmake --install <build> --prefix <dir>` puts the libraries, the headers
# (ours and the generated rtgs_regs.h / rtgs_blocks.h), the rtgs-vp binary, a CMake package
# (find_package(rtgs-vp) -> rtgs-vp::platform, rtgs-vp::driver) and pkg-config files in place.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

get_property(_targets GLOBAL PROPERTY RTGS_EXPORT_TARGETS)
get_property(_headers GLOBAL PROPERTY RTGS_HEADER_DIRS)
list(REMOVE_DUPLICATES _headers)
set(_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/rtgs-vp)

install(TARGETS ${_targets} EXPORT rtgs-vp-targets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(dir ${_headers})
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp" PATTERN "*.def")
endforeach()
install(TARGETS rtgs-vp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS rtgs_imgcodecs LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})  # dlopen'ed, not linked
install(EXPORT rtgs-vp-targets NAMESPACE rtgs-vp:: DESTINATION ${_cmake_dir})

# The SystemC the SDK was built against. Our own build of it (scripts/lib/common.sh, inside the
# tree) is installed with the SDK, so the install tree stands alone; an outside install
# (SYSTEMC_HOME) is referred to where it is.
get_filename_component(RTGS_SYSTEMC_PREFIX "${RTGS_SYSTEMC_LIBDIR}" DIRECTORY)
string(FIND "${RTGS_SYSTEMC_PREFIX}/" "${PROJECT_SOURCE_DIR}/" _in_src)
string(FIND "${RTGS_SYSTEMC_PREFIX}/" "${PROJECT_BINARY_DIR}/" _in_bin)
if(_in_src EQUAL 0 OR _in_bin EQUAL 0)
  set(RTGS_SYSTEMC_BUNDLED ON)
  install(DIRECTORY ${RTGS_SYSTEMC_PREFIX}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(DIRECTORY ${RTGS_SYSTEMC_PREFIX}/lib/ DESTINATION ${CMAKE_INSTALL_LIBDIR})
  set(RTGS_PC_SYSTEMC_LIBDIR "\${libdir}")
  set(RTGS_PC_SYSTEMC_CFLAGS "")
  set(RTGS_PKG_SYSTEMC_HINT "\${PACKAGE_PREFIX_DIR}")
  set_target_properties(rtgs-vp PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
else()
  set(RTGS_SYSTEMC_BUNDLED OFF)
  set_target_properties(rtgs-vp PROPERTIES INSTALL_RPATH "${RTGS_SYSTEMC_LIBDIR};$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  set(RTGS_PC_SYSTEMC_LIBDIR "${RTGS_SYSTEMC_LIBDIR}")
  set(RTGS_PC_SYSTEMC_CFLAGS " -I${RTGS_SYSTEMC_PREFIX}/include")
  set(RTGS_PKG_SYSTEMC_HINT "${RTGS_SYSTEMC_PREFIX}")
endif()
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sdk/rtgs-vp-config.cmake.in
  ${PROJECT_BINARY_DIR}/sdk/rtgs-vp-config.cmake INSTALL_DESTINATION ${_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/sdk/rtgs-vp-config-version.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/sdk/rtgs-vp-config.cmake ${PROJECT_BINARY_DIR}/sdk/rtgs-vp-config-version.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FindOpenCVModules.cmake
        DESTINATION ${_cmake_dir})

# pkg-config: the C driver alone (rtgs-vp-driver: for a driver built against hardware or a
# client of `rtgs-vp serve`) and the whole platform (rtgs-vp) in link order.
set(RTGS_PC_LIBS "")
foreach(lib rtgs_soc rtgs_slam_platform rtgs_slam rtgs_dataset rtgs_mod_accelerator rtgs_mod_rendering_engine
            rtgs_mod_wsu rtgs_mod_gmu rtgs_mod_stage_buffer rtgs_mod_preprocessing_engine rtgs_mod_merging_tree
            rtgs_mod_pose_unit rtgs_mod_gsc rtgs_firmware rtgs_mod_controller rtgs_timing rtgs_platform rtgs_golden
            rtgs_driver rtgs_common)
  if(TARGET ${lib})
    string(APPEND RTGS_PC_LIBS " -l${lib}")
  endif()
endforeach()
# OpenCV: Debian's per-module packages ship no opencv4.pc, so its libraries go in by path.
get_target_property(_cv_libs rtgs::opencv INTERFACE_LINK_LIBRARIES)
get_target_property(_cv_inc rtgs::opencv INTERFACE_INCLUDE_DIRECTORIES)
list(JOIN _cv_libs " " RTGS_PC_OPENCV_LIBS)
set(RTGS_PC_OPENCV_CFLAGS "")
foreach(d ${_cv_inc})
  string(APPEND RTGS_PC_OPENCV_CFLAGS " -I${d}")
endforeach()
foreach(pc rtgs-vp rtgs-vp-driver)
  configure_file(${PROJECT_SOURCE_DIR}/cmake/sdk/${pc}.pc.in ${PROJECT_BINARY_DIR}/sdk/${pc}.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/sdk/${pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()

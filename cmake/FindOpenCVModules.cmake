# Finds the OpenCV modules rtgs-vp uses (core, imgproc, imgcodecs, calib3d).
# Uses OpenCV's own CMake package when installed (libopencv-dev or a source build);
# otherwise finds the per-module Debian -dev packages (which ship no CMake package).
# Defines the imported target rtgs::opencv.
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs calib3d)
if(OpenCV_FOUND)
  add_library(rtgs::opencv INTERFACE IMPORTED)
  set_target_properties(rtgs::opencv PROPERTIES
    INTERFACE_LINK_LIBRARIES "${OpenCV_LIBS}"
    INTERFACE_INCLUDE_DIRECTORIES "${OpenCV_INCLUDE_DIRS}")
  set(OpenCVModules_FOUND TRUE)
  return()
endif()
find_path(OPENCV_MODULES_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
set(_libs)
foreach(m core imgproc imgcodecs calib3d)
  find_library(OPENCV_${m}_LIBRARY NAMES opencv_${m})
  list(APPEND _libs ${OPENCV_${m}_LIBRARY})
endforeach()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenCVModules REQUIRED_VARS OPENCV_MODULES_INCLUDE_DIR
  OPENCV_core_LIBRARY OPENCV_imgproc_LIBRARY OPENCV_imgcodecs_LIBRARY OPENCV_calib3d_LIBRARY)
if(OpenCVModules_FOUND)
  add_library(rtgs::opencv INTERFACE IMPORTED)
  set_target_properties(rtgs::opencv PROPERTIES
    INTERFACE_LINK_LIBRARIES "${_libs}"
    INTERFACE_INCLUDE_DIRECTORIES "${OPENCV_MODULES_INCLUDE_DIR}")
endif()

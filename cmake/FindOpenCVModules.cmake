# Finds the OpenCV modules rtgs-vp uses (core, imgproc, imgcodecs, calib3d).
# Uses OpenCV's own CMake package when installed (libopencv-dev or a source build);
# otherwise finds the per-module Debian -dev packages (which ship no CMake package).
# Defines the imported targets rtgs::opencv (core, imgproc, calib3d) and rtgs::opencv_imgcodecs
# (only librtgs_imgcodecs.so links it: its start-up is costly, host/dataset/include/rtgs/dataset/imgio.hpp).
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs calib3d)
if(OpenCV_FOUND)
  add_library(rtgs::opencv INTERFACE IMPORTED)
  set_target_properties(rtgs::opencv PROPERTIES
    INTERFACE_LINK_LIBRARIES "opencv_core;opencv_imgproc;opencv_calib3d"
    INTERFACE_INCLUDE_DIRECTORIES "${OpenCV_INCLUDE_DIRS}")
  add_library(rtgs::opencv_imgcodecs INTERFACE IMPORTED)
  set_target_properties(rtgs::opencv_imgcodecs PROPERTIES INTERFACE_LINK_LIBRARIES "opencv_imgcodecs")
  set(OpenCVModules_FOUND TRUE)
  return()
endif()
find_path(OPENCV_MODULES_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
foreach(m core imgproc imgcodecs calib3d)
  find_library(OPENCV_${m}_LIBRARY NAMES opencv_${m})
endforeach()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenCVModules REQUIRED_VARS OPENCV_MODULES_INCLUDE_DIR
  OPENCV_core_LIBRARY OPENCV_imgproc_LIBRARY OPENCV_imgcodecs_LIBRARY OPENCV_calib3d_LIBRARY)
if(OpenCVModules_FOUND)
  add_library(rtgs::opencv INTERFACE IMPORTED)
  set_target_properties(rtgs::opencv PROPERTIES
    INTERFACE_LINK_LIBRARIES "${OPENCV_core_LIBRARY};${OPENCV_imgproc_LIBRARY};${OPENCV_calib3d_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${OPENCV_MODULES_INCLUDE_DIR}")
  add_library(rtgs::opencv_imgcodecs INTERFACE IMPORTED)
  set_target_properties(rtgs::opencv_imgcodecs PROPERTIES INTERFACE_LINK_LIBRARIES "${OPENCV_imgcodecs_LIBRARY}")
endif()

# A driver program of your own against the installed rtgs-vp SDK:
#   cmake -S examples/driver -B build-example -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build build-example && build-example/render_frame [out.ppm]
cmake_minimum_required(VERSION 3.19)
project(rtgs-example-driver LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(rtgs-vp 0.1 REQUIRED)

add_executable(render_frame render_frame.cpp)
target_link_libraries(render_frame PRIVATE rtgs-vp::platform)
# libsystemc is shared: find it at run time without LD_LIBRARY_PATH.
set_target_properties(render_frame PROPERTIES BUILD_RPATH "${rtgs-vp_SYSTEMC_LIBDIR}")

# An SM firmware plug-in built outside rtgs-vp, against the installed SDK:
#   cmake -S examples/firmware -B build-fw -DCMAKE_PREFIX_PATH=<install prefix> && cmake --build build-fw
#   rtgs-vp serve --socket /tmp/rtgs.sock --firmware build-fw/libown_loop.so
cmake_minimum_required(VERSION 3.19)
project(rtgs-example-firmware LANGUAGES C)
set(CMAKE_C_STANDARD 99)
find_package(rtgs-vp 0.1 REQUIRED)
add_library(own_loop MODULE own_loop.c)
target_link_libraries(own_loop PRIVATE rtgs-vp::headers)  # the ABI is headers only
set_target_properties(own_loop PROPERTIES C_VISIBILITY_PRESET hidden)

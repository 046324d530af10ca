# The driver as its own process, against the installed rtgs-vp SDK:
#   cmake -S examples/client -B build-client -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build build-client
#   rtgs-vp serve --socket /tmp/rtgs.sock &  build-client/demo_client /tmp/rtgs.sock --frames 4
#   build-client/demo_inprocess --frames 4      # the same application inside the simulation
cmake_minimum_required(VERSION 3.19)
project(rtgs-example-client LANGUAGES C CXX)
set(CMAKE_C_STANDARD 99)
set(CMAKE_CXX_STANDARD 17)
find_package(rtgs-vp 0.1 REQUIRED)

add_executable(demo_client client_main.c demo.c)         # C99, no SystemC: runs under gdb / valgrind
target_link_libraries(demo_client PRIVATE rtgs-vp::client m)
add_executable(demo_inprocess inprocess_main.cpp demo.c)
target_link_libraries(demo_inprocess PRIVATE rtgs-vp::platform m)
set_target_properties(demo_inprocess PROPERTIES BUILD_RPATH "${rtgs-vp_SYSTEMC_LIBDIR}")

# examples/client built in the tree (its own CMakeLists.txt builds it against an installed SDK):
# the demo application through `serve` (rtgs-demo-client) and in-process (rtgs-demo-inprocess),
# for the tests (tests/e2e/serve_check.py) and scripts/bench-serve.sh.
set(DEMO ${PROJECT_SOURCE_DIR}/examples/client)
add_executable(rtgs-demo-client ${DEMO}/client_main.c ${DEMO}/demo.c)
set_target_properties(rtgs-demo-client PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_link_libraries(rtgs-demo-client PRIVATE rtgs_client m)
add_executable(rtgs-demo-inprocess ${DEMO}/inprocess_main.cpp ${DEMO}/demo.c)
set_target_properties(rtgs-demo-inprocess PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_link_libraries(rtgs-demo-inprocess PRIVATE rtgs_soc m)
foreach(t rtgs-demo-client rtgs-demo-inprocess)
  rtgs_target_defaults(${t})
  set_target_properties(${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endforeach()

# Firmware plug-ins: examples/firmware's own_loop and the test plug-ins (tests/firmware).
foreach(src ${PROJECT_SOURCE_DIR}/examples/firmware/own_loop.c ${PROJECT_SOURCE_DIR}/tests/firmware/lazy.c
            ${PROJECT_SOURCE_DIR}/tests/firmware/wrong_abi.c ${PROJECT_SOURCE_DIR}/tests/firmware/bad_insert.c)
  get_filename_component(n ${src} NAME_WE)
  add_library(rtgs-fw-${n} MODULE ${src})
  target_include_directories(rtgs-fw-${n} PRIVATE ${PROJECT_SOURCE_DIR}/firmware/include
                             $<TARGET_PROPERTY:rtgs_driver,INTERFACE_INCLUDE_DIRECTORIES>)
  add_dependencies(rtgs-fw-${n} rtgs_regmap_gen)
  set_target_properties(rtgs-fw-${n} PROPERTIES C_STANDARD 99 C_VISIBILITY_PRESET hidden PREFIX "lib"
                        LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/firmware-plugins OUTPUT_NAME ${n})
  rtgs_target_defaults(rtgs-fw-${n})
endforeach()

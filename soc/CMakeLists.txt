# rtgs_soc: the SoC top level wiring the platform models (platform/) and the RTGS units
# (modules/); the run commands; the rtgs-vp binary (app/).
set(RTGS_SOC_SOURCES src/soc.cpp src/tracer.cpp src/selftest.cpp src/render_run.cpp src/sm_program.cpp src/serve.cpp)
if(TARGET rtgs_slam)
  list(APPEND RTGS_SOC_SOURCES src/slam_run.cpp src/html_report.cpp src/sweep.cpp src/compare.cpp)
endif()

# report.html's scripts, inlined at build time: Chart.js from Debian's libjs-chart.js (3.9.1 on
# bookworm; scripts/lib/common.sh installs it) and our own page template and report.js.
find_file(RTGS_CHARTJS chart.min.js PATHS /usr/share/javascript/chart.js NO_DEFAULT_PATH
          DOC "Chart.js UMD build inlined into report.html")
if(NOT RTGS_CHARTJS)
  message(FATAL_ERROR "rtgs-vp: Chart.js not found (install Debian's libjs-chart.js, as scripts/test.sh "
                      "does, or pass -DRTGS_CHARTJS=/path/to/chart.min.js)")
endif()
set(RTGS_ASSET_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
foreach(asset "chartjs=${RTGS_CHARTJS}" "report_template=${CMAKE_CURRENT_SOURCE_DIR}/report/report.html"
              "report_js=${CMAKE_CURRENT_SOURCE_DIR}/report/report.js"
              "sweep_template=${CMAKE_CURRENT_SOURCE_DIR}/report/sweep.html")
  string(REPLACE "=" ";" kv "${asset}")
  list(GET kv 0 name)
  list(GET kv 1 file)
  add_custom_command(OUTPUT ${RTGS_ASSET_DIR}/asset_${name}.cpp
    COMMAND ${CMAKE_COMMAND} -DIN=${file} -DOUT=${RTGS_ASSET_DIR}/asset_${name}.cpp -DNAME=${name}
            -P ${PROJECT_SOURCE_DIR}/cmake/EmbedAsset.cmake
    DEPENDS ${file} ${PROJECT_SOURCE_DIR}/cmake/EmbedAsset.cmake
    COMMENT "Inlining ${name} for report.html")
  list(APPEND RTGS_SOC_ASSETS ${RTGS_ASSET_DIR}/asset_${name}.cpp)
endforeach()
if(TARGET rtgs_slam)
  list(APPEND RTGS_SOC_SOURCES ${RTGS_SOC_ASSETS})
endif()
rtgs_add_library(rtgs_soc SOURCES ${RTGS_SOC_SOURCES}
  DEPS rtgs_platform rtgs_mod_controller rtgs_mod_accelerator rtgs_firmware rtgs_driver)
if(TARGET rtgs_slam)
  target_link_libraries(rtgs_soc PUBLIC rtgs_slam PRIVATE rtgs_slam_platform rtgs_dataset rtgs::opencv yaml-cpp)
  target_compile_definitions(rtgs_soc PUBLIC RTGS_HAVE_SLAM=1)
endif()

add_executable(rtgs-vp app/main.cpp)
target_link_libraries(rtgs-vp PRIVATE rtgs_dataset rtgs_soc rtgs_platform rtgs_golden rtgs_common CLI11::CLI11 rtgs::opencv)
rtgs_target_defaults(rtgs-vp)
set_target_properties(rtgs-vp PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

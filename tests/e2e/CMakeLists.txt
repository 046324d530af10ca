# End-to-end tests: the rtgs-vp binary driven from the command line.
set(VP $<TARGET_FILE:rtgs-vp>)

function(rtgs_cli_test name)
  cmake_parse_arguments(A "WILL_FAIL" "REGEX;FAIL_REGEX;LABEL" "COMMAND" ${ARGN})
  if(NOT A_LABEL)
    set(A_LABEL e2e)
  endif()
  add_test(NAME "${A_LABEL}: ${name}" COMMAND ${A_COMMAND})
  set_tests_properties("${A_LABEL}: ${name}" PROPERTIES LABELS ${A_LABEL} ENVIRONMENT "${RTGS_TEST_ENV}" TIMEOUT 600)
  if(A_REGEX)
    set_tests_properties("${A_LABEL}: ${name}" PROPERTIES PASS_REGULAR_EXPRESSION "${A_REGEX}")
  endif()
  if(A_FAIL_REGEX)
    set_tests_properties("${A_LABEL}: ${name}" PROPERTIES FAIL_REGULAR_EXPRESSION "${A_FAIL_REGEX}")
  endif()
  if(A_WILL_FAIL)
    set_tests_properties("${A_LABEL}: ${name}" PROPERTIES WILL_FAIL TRUE)
  endif()
endfunction()

# Runs a command and checks its exit code is exactly `code` and its stderr matches `regex`.
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.sh)
function(rtgs_cli_expect name code regex)
  rtgs_cli_test(${name} COMMAND bash ${EXPECT} ${code} "${regex}" ${ARGN})
endfunction()

rtgs_cli_test("version names both versions" COMMAND ${VP} --version
  REGEX "rtgs-vp ${PROJECT_VERSION} \\(built against SystemC [0-9.]+")
rtgs_cli_test("help lists subcommands" COMMAND ${VP} --help REGEX "run.*render.*gen-scene")

rtgs_cli_test("dump-config shows paper defaults" COMMAND ${VP} --dump-config REGEX "alpha_cycles: 12")
rtgs_cli_test("dump-config applies --set" COMMAND ${VP} --set re.alpha_cycles=7 --dump-config REGEX "alpha_cycles: 7 ")
rtgs_cli_expect("unknown key is an error naming it" 2 "unknown configuration key 'no.such.key'" ${VP} --set no.such.key=1)
rtgs_cli_expect("out-of-range value names key and range" 2 "re.count.*-3.*\\[1, 1024\\]" ${VP} --set re.count=-3)
rtgs_cli_expect("malformed override" 2 "expected key=value" ${VP} --set re.count)
rtgs_cli_expect("missing config file" 2 "does-not-exist.yaml" ${VP} --config does-not-exist.yaml)
rtgs_cli_expect("bad log level" 2 "unknown log level 'loud'" ${VP} --log re=loud)

rtgs_cli_test("docs/configuration-reference.md is generated from the schema"
  COMMAND bash -c "$<TARGET_FILE:rtgs-vp> --config-reference | diff -u ${PROJECT_SOURCE_DIR}/docs/configuration-reference.md -")
rtgs_cli_test("shipped example configs load" COMMAND ${VP} --config ${PROJECT_SOURCE_DIR}/configs/small-accelerator.yaml --dump-config
  REGEX "count: 4 ")
rtgs_cli_test("docs/register-map.md is generated from memory_map.yaml"
  COMMAND diff -u ${PROJECT_SOURCE_DIR}/docs/register-map.md ${PROJECT_BINARY_DIR}/generated/register-map.md)
rtgs_cli_test("smoke runs the frame protocol on the SoC" COMMAND ${VP} smoke --frames 8 REGEX "8/8 frames.*platform ok")
rtgs_cli_test("VCD opens in GTKWave tools and --trace filters"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vcd_check.sh ${VP} ${CMAKE_CURRENT_BINARY_DIR}/vcd ${PROJECT_SOURCE_DIR}/docs/rtgs-vp.gtkw)
set(PLY2 ${CMAKE_CURRENT_SOURCE_DIR}/data/two_gaussians.ply)
set(ROUT ${CMAKE_CURRENT_BINARY_DIR}/render)
file(MAKE_DIRECTORY ${ROUT})
rtgs_cli_test("render --golden writes colour and depth PNGs"
  COMMAND bash -c "rm -f ${ROUT}/c.png ${ROUT}/d.png && $<TARGET_FILE:rtgs-vp> render --golden --ply ${PLY2} --pose 0,0,0,0,0,0,1 --intrinsics 100,100,31.5,23.5 --size 64x48 --out ${ROUT}/c.png --depth-out ${ROUT}/d.png && test -s ${ROUT}/c.png && test -s ${ROUT}/d.png && echo files-ok"
  REGEX "2 Gaussians \\(2 visible\\).*files-ok")
rtgs_cli_expect("render: malformed pose" 2 "--pose: expected 7 comma-separated numbers" ${VP} render --golden --ply ${PLY2} --pose 0,0,0,1 --intrinsics 100,100,31.5,23.5 --size 64x48 --out ${ROUT}/x.png)
rtgs_cli_expect("render: non-numeric intrinsics" 2 "--intrinsics: 'abc' is not a finite number" ${VP} render --golden --ply ${PLY2} --pose 0,0,0,0,0,0,1 --intrinsics 100,abc,31.5,23.5 --size 64x48 --out ${ROUT}/x.png)
rtgs_cli_expect("render: bad size" 2 "--size: '64by48' is not WxH" ${VP} render --golden --ply ${PLY2} --pose 0,0,0,0,0,0,1 --intrinsics 100,100,31.5,23.5 --size 64by48 --out ${ROUT}/x.png)
rtgs_cli_expect("render: zero quaternion" 2 "quaternion" ${VP} render --golden --ply ${PLY2} --pose 0,0,0,0,0,0,0 --intrinsics 100,100,31.5,23.5 --size 64x48 --out ${ROUT}/x.png)
rtgs_cli_expect("render: missing PLY names the file" 2 "nope.ply" ${VP} render --golden --ply ${ROUT}/nope.ply --pose 0,0,0,0,0,0,1 --intrinsics 100,100,31.5,23.5 --size 64x48 --out ${ROUT}/x.png)
rtgs_cli_expect("render: unwritable output" 1 "cannot write" ${VP} render --golden --ply ${PLY2} --pose 0,0,0,0,0,0,1 --intrinsics 100,100,31.5,23.5 --size 64x48 --out /nonexistent/dir/x.png)
rtgs_cli_test("render on the Rendering Engines equals the golden render"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/render_equal.sh ${VP} ${PLY2} ${ROUT}
  REGEX "render \\(platform\\).*per-RE busy cycles.*identical")
set(GOUT ${CMAKE_CURRENT_BINARY_DIR}/scenes)
rtgs_cli_test("gen-scene writes the TUM layout"
  COMMAND bash -c "rm -rf ${GOUT}/tum && $<TARGET_FILE:rtgs-vp> gen-scene --out ${GOUT}/tum --format tum --frames 3 --size 64x48 && test -s ${GOUT}/tum/rgb.txt && test -s ${GOUT}/tum/groundtruth.txt && ls ${GOUT}/tum/depth | wc -l"
  REGEX "wrote 3 frames of 64x48 in tum layout.*--intrinsics 51.2,51.2,31.5,23.5.*3")
rtgs_cli_test("gen-scene writes the Replica layout"
  COMMAND bash -c "rm -rf ${GOUT}/rep && $<TARGET_FILE:rtgs-vp> gen-scene --out ${GOUT}/rep --format replica --frames 2 --size 64x48 && test -s ${GOUT}/rep/traj.txt && ls ${GOUT}/rep/results | wc -l"
  REGEX "replica layout.*4")
rtgs_cli_expect("gen-scene: bad size" 2 "--size: '0x48'" ${VP} gen-scene --out ${GOUT}/bad --size 0x48)
rtgs_cli_expect("gen-scene: unknown format" 2 "format" ${VP} gen-scene --out ${GOUT}/bad --format kitti)
set(RUNOUT ${CMAKE_CURRENT_BINARY_DIR}/runs)
set(TINY --frames 4 --size 64x48 --set slam.init_iters=40 --set slam.mapping_iters=10 --set slam.tracking_iters=40)
rtgs_cli_test("run on the built-in scene: functional engine, complete report"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_check.sh ${VP} ${RUNOUT}/functional functional ${TINY})
rtgs_cli_test("run on the built-in scene: platform engine, complete report, small tracking error"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_check.sh ${VP} ${RUNOUT}/platform platform ${TINY})
rtgs_cli_expect("run: missing dataset folder names it" 2 "no-such-seq" ${VP} run --dataset ${RUNOUT}/no-such-seq --out ${RUNOUT}/x)
rtgs_cli_expect("run: bad intrinsics" 2 "intrinsics" ${VP} run --dataset ${GOUT}/tum --intrinsics 1,2,3 --out ${RUNOUT}/x)

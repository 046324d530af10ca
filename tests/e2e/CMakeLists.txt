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
rtgs_cli_test("host software reaches the device only through driver, registers and memory"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/boundary_check.sh ${PROJECT_SOURCE_DIR} REGEX "ok: [0-9]+ host sources")
rtgs_cli_test("the speed-bounds experiment's patch still applies (scripts/bench/experiments)"
  COMMAND bash -c "cd ${PROJECT_SOURCE_DIR} && git apply --check scripts/bench/experiments/speed-bounds.patch && echo applies"
  REGEX "applies")
rtgs_cli_test("shipped example configs load" COMMAND ${VP} --config ${PROJECT_SOURCE_DIR}/configs/small-accelerator.yaml --dump-config
  REGEX "count: 4 ")
rtgs_cli_test("docs/register-map.md is generated from memory_map.yaml"
  COMMAND diff -u ${PROJECT_SOURCE_DIR}/docs/register-map.md ${PROJECT_BINARY_DIR}/generated/register-map.md)
rtgs_cli_test("the installed SDK builds and runs examples/ (CMake package and pkg-config)"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sdk_install.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/sdk
  REGEX "ok: installed SDK")
rtgs_cli_test("serve: the demo through the socket equals in-process; crashed clients, bad messages"
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/serve_check.py ${VP} $<TARGET_FILE:rtgs-demo-client>
          $<TARGET_FILE:rtgs-demo-inprocess> ${CMAKE_CURRENT_BINARY_DIR}/serve
  REGEX "ok: serve.json lists" FAIL_REGEX "FAIL:")
rtgs_cli_test("serve --firmware: a plug-in's frames, one that never writes Input_done, bad plug-ins"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/serve_firmware.sh ${VP} $<TARGET_FILE:rtgs-demo-client>
          ${PROJECT_BINARY_DIR}/firmware-plugins ${CMAKE_CURRENT_BINARY_DIR}/serve-firmware
  REGEX "ok: firmware plug-ins" FAIL_REGEX "FAIL:")
rtgs_cli_test("serve: the C99 client runs under valgrind, no error, same lines"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/serve_valgrind.sh ${VP} $<TARGET_FILE:rtgs-demo-client>
          ${CMAKE_CURRENT_BINARY_DIR}/serve-valgrind
  REGEX "ok: the client under valgrind" FAIL_REGEX "FAIL:")
set_tests_properties("e2e: serve: the C99 client runs under valgrind, no error, same lines" PROPERTIES SKIP_RETURN_CODE 77)
rtgs_cli_test("run --firmware: the plug-in's Steps 1-2, insertion and pruning in a SLAM run; refused runs"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_firmware.sh ${VP} ${PROJECT_BINARY_DIR}/firmware-plugins
          ${CMAKE_CURRENT_BINARY_DIR}/run-firmware
  REGEX "ok: run --firmware" FAIL_REGEX "FAIL:")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/serve-bad)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/serve-bad/plain-file "not a socket")
rtgs_cli_expect("serve: socket in a missing folder" 2 "cannot listen on .*no-such-dir/s.sock: No such file or directory"
  ${VP} serve --socket ${CMAKE_CURRENT_BINARY_DIR}/no-such-dir/s.sock)
rtgs_cli_expect("serve: socket path is a regular file" 2 "plain-file exists and is not a socket"
  ${VP} serve --socket ${CMAKE_CURRENT_BINARY_DIR}/serve-bad/plain-file)
rtgs_cli_expect("serve: socket path too long" 2 "a path of 1 to 107 bytes is needed"
  ${VP} serve --socket /tmp/xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx.sock)
rtgs_cli_expect("serve: --socket is required" 2 "--socket is required" ${VP} serve)
rtgs_cli_expect("serve: bad --message-timeout" 2 "message-timeout" ${VP} serve --socket /tmp/x.sock --message-timeout 0)
rtgs_cli_expect("client: no server at the socket" 1 "cannot connect to .*nobody.sock.*is `rtgs-vp serve --socket"
  $<TARGET_FILE:rtgs-demo-client> ${CMAKE_CURRENT_BINARY_DIR}/serve-bad/nobody.sock)
rtgs_cli_expect("client: bad demo argument" 2 "bad argument '--frames'" $<TARGET_FILE:rtgs-demo-client> /tmp/x.sock --frames 0)
rtgs_cli_expect("bad input: image codecs that cannot be loaded" 1 "cannot load the image codecs .*set RTGS_IMGCODECS"
  env RTGS_IMGCODECS=${CMAKE_CURRENT_BINARY_DIR}/no-such-codecs.so ${VP} render --golden --ply ${CMAKE_CURRENT_SOURCE_DIR}/data/two_gaussians.ply
  --pose 0,0,0,0,0,0,1 --intrinsics 100,100,31.5,23.5 --size 64x48 --out ${CMAKE_CURRENT_BINARY_DIR}/codecs.png)
rtgs_cli_test("docs/block-layouts.md is generated from blocks.yaml"
  COMMAND diff -u ${PROJECT_SOURCE_DIR}/docs/block-layouts.md ${PROJECT_BINARY_DIR}/generated/block-layouts.md)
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
rtgs_cli_test("run: accounting on a real run (per unit the states partition the frame time, per-initiator bytes sum to each level, DRAM no more than the L2 misses and write-backs, energy per level from its actions)"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/accounting.sh ${VP} ${RUNOUT}/accounting ${TINY} REGEX "ok: accounting holds")
rtgs_cli_test("run: accounting on an edge-GPU run (the units idle through every frame's simulated time, no plug-in energy)"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/accounting.sh ${VP} ${RUNOUT}/accounting-gpu --hw edge-gpu ${TINY} REGEX "ok: accounting holds")
rtgs_cli_test("run: accounting on a run from --init-map (frame 0 has no work: no time, no energy)"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/accounting.sh ${VP} ${RUNOUT}/accounting-init --from-map ${TINY} REGEX "ok: accounting holds")
rtgs_cli_test("metamorphic: half the L2 or DRAM bandwidth never shortens a frame, deeper FIFOs never lengthen one, more REs never lengthen the rendering, a map beyond the L2 raises the DRAM traffic"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/metamorphic.sh ${VP} ${RUNOUT}/metamorphic REGEX "ok: metamorphic")
rtgs_cli_test("run --timeline writes a Chrome trace with a track per unit instance"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/timeline.sh ${VP} ${RUNOUT}/tl 0,1,2,3 ${TINY} REGEX "ok: timeline")
rtgs_cli_test("run --timeline FILE.json.gz writes it gzip-compressed"
  COMMAND env RTGS_TL_GZ=1 bash ${CMAKE_CURRENT_SOURCE_DIR}/timeline.sh ${VP} ${RUNOUT}/tlgz 0,1,2,3 ${TINY}
  REGEX "gzip: [0-9]+ bytes.*ok: timeline")
rtgs_cli_test("run --timeline-frames limits the timeline to those frames"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/timeline.sh ${VP} ${RUNOUT}/tl2 1,2 --timeline-frames 1-2 ${TINY}
  REGEX "ok: timeline.*2 frames")
rtgs_cli_test("run --timeline: an unwritable path is an error before anything is written"
  COMMAND bash -c "rm -rf ${RUNOUT}/tl3 && touch ${RUNOUT}/a-file && bash ${EXPECT} 2 'cannot write the timeline .*/a-file/t.json' $<TARGET_FILE:rtgs-vp> run --out ${RUNOUT}/tl3 --timeline ${RUNOUT}/a-file/t.json --frames 2 && test ! -e ${RUNOUT}/tl3 && echo nothing-written"
  REGEX "nothing-written")
rtgs_cli_expect("run --timeline needs the platform engine" 2 "--timeline records the modelled units: it needs --engine platform"
  ${VP} run --engine functional --out ${RUNOUT}/tl4 --timeline ${RUNOUT}/tl4.json ${TINY})
rtgs_cli_expect("run --timeline-frames: B before A" 2 "--timeline-frames: '3-1' is not A-B or A"
  ${VP} run --out ${RUNOUT}/tl5 --timeline ${RUNOUT}/tl5.json --timeline-frames 3-1 ${TINY})
rtgs_cli_expect("run --timeline-frames without --timeline" 2 "--timeline-frames needs --timeline FILE"
  ${VP} run --out ${RUNOUT}/tl6 --timeline-frames 1 ${TINY})
rtgs_cli_test("sweep: a 4-point grid through GNU parallel, failing points as rows, re-run skips finished points"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_parallel.sh ${VP} ${RUNOUT}/sweep REGEX "ok: 4 points")
rtgs_cli_test("run --dry-run checks the inputs and writes nothing"
  COMMAND bash -c "rm -rf ${RUNOUT}/dry && $<TARGET_FILE:rtgs-vp> run --dry-run --frames 3 --out ${RUNOUT}/dry && test ! -e ${RUNOUT}/dry && echo nothing-written"
  REGEX "dry run: synthetic-seed1 \\(3 frames, 160x120\\).*inputs and arguments ok.*nothing-written")
rtgs_cli_expect("run --dry-run: an output folder that cannot be made" 2 "cannot create output folder '/proc/x/y'"
  ${VP} run --dry-run --out /proc/x/y)
rtgs_cli_test("sweep: a bad run: argument is refused before anything is launched; --dry-run lists and checks the points"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_error.sh ${VP} ${RUNOUT}/sweep-error REGEX "ok: a bad run: argument" FAIL_REGEX "FAIL:")
rtgs_cli_test("sweep: run arguments as axes (args: --size, --seed); refused args: axes"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_args.sh ${VP} ${RUNOUT}/sweep-args REGEX "ok: run arguments as axes" FAIL_REGEX "FAIL:")
rtgs_cli_test("sweep --sample: Latin-hypercube and random subsets of a grid; an oversized sample refused"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_sample.sh ${VP} ${RUNOUT}/sweep-sample REGEX "ok: --sample draws" FAIL_REGEX "FAIL:")
rtgs_cli_test("sweep: zipped axes vary together; zips of other lengths, of one key, or doubling a set: key refused"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_zip.sh ${VP} ${RUNOUT}/sweep-zip REGEX "ok: zipped axes" FAIL_REGEX "FAIL:")
rtgs_cli_test("sweep: a where: constraint keeps the points it holds for; malformed constraints refused"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_where.sh ${VP} ${RUNOUT}/sweep-where REGEX "ok: where: constraints" FAIL_REGEX "FAIL:")
rtgs_cli_test("sweep.html in Chromium: the chart with its Pareto front, links to every point's report, human units"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_html.sh ${VP} ${RUNOUT}/sweep-html REGEX "ok: sweep.html drawn" FAIL_REGEX "FAIL:")
rtgs_cli_test("sweep: SIGINT / SIGTERM to the sweep stop it safely (interrupted, not failed; nothing left running; a re-run finishes)"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_stop.sh ${VP} ${RUNOUT}/sweep-stop REGEX "ok: SIGINT and SIGTERM" FAIL_REGEX "FAIL:")
rtgs_cli_test("sweep: the Slurm executor submits one job array to a local single-node Slurm"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_slurm.sh ${VP} ${RUNOUT}/sweep-slurm REGEX "ok: Slurm job array" LABEL slow)
set(GRIDS ${CMAKE_CURRENT_SOURCE_DIR}/data/grids)
foreach(case "out_of_range;line 3: configuration key 're.count': out-of-range value '0'"
             "unknown_key;line 3: unknown configuration key 'no.such.key'"
             "empty_axis;line 3: axis 're.count' is empty"
             "unknown_grid_key;line 3: unknown grid key 'sweep_me'"
             "malformed;line 3: malformed YAML")
  list(GET case 0 name)
  list(GET case 1 msg)
  rtgs_cli_test("sweep: bad grid (${name}) is an error naming the line, nothing written"
    COMMAND bash -c "rm -rf ${RUNOUT}/badsweep-${name} && bash ${EXPECT} 2 \"${msg}\" $<TARGET_FILE:rtgs-vp> sweep --grid ${GRIDS}/${name}.yaml --out ${RUNOUT}/badsweep-${name} && test ! -e ${RUNOUT}/badsweep-${name} && echo nothing-written"
    REGEX "nothing-written")
endforeach()
foreach(engine platform functional)
  rtgs_cli_test("report.html of a ${engine} run loads in a headless browser with every chart drawn"
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_browser.sh ${VP} ${RUNOUT}/html-${engine} ${engine} ${TINY}
    REGEX "ok: report.html")
endforeach()
rtgs_cli_test("functional and platform engines give the same SLAM run (keyframe mapping with pose refinement, pruning, downsampling; --hw rtgs, baseline, edge-gpu)"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/engines_equal.sh ${VP} ${RUNOUT}/engines-equal --frames 8 --size 64x48
          --set slam.init_iters=300 --set slam.mapping_iters=30 --set slam.kf_interval=2
          --set slam.kf_translation=0.02 --set slam.kf_min_translation=0.01
  REGEX "ok: engines agree")
# Injected faults (fault.*; docs/bad-input.md "Injected faults"): each reported by the driver,
# the device or the SMs, through the real driver path.
set(FAULTRUN --quiet --set slam.init_iters=20 --set slam.tracking_iters=10)
rtgs_cli_test("fault: lost interrupts are found by the driver's watchdog, and the run says so"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fault_irq.sh ${VP} ${RUNOUT}/fault-irq lost
  REGEX "took no interrupt in [0-9]+ device frames")
rtgs_cli_test("fault: lost interrupts: report.json counts no interrupt and a watchdog wake-up per device frame"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fault_irq.sh ${VP} ${RUNOUT}/fault-irq2 lost REGEX "ok: driver")
rtgs_cli_test("fault: a clean run takes an interrupt per device frame and no watchdog wake-up"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fault_irq.sh ${VP} ${RUNOUT}/fault-none clean REGEX "ok: driver")
rtgs_cli_expect("fault: Input_done with a wrong frame id: the device names the flag and both frames" 1
  "frame 3: Input_done carries frame 4 but the device runs frame 3"
  ${VP} ${FAULTRUN} --set fault.corrupt_flag=input_done --set fault.corrupt_flag_frame=3 run --frames 2 --size 64x48 --out ${RUNOUT}/fault-input)
rtgs_cli_expect("fault: gradient_ready with a wrong frame id: the SM firmware reports it" 1
  "frame 3: SM firmware: gradient_ready for frame 3 iteration 0 carried another frame id"
  ${VP} ${FAULTRUN} --set fault.corrupt_flag=gradient_ready --set fault.corrupt_flag_frame=3 run --frames 2 --size 64x48 --out ${RUNOUT}/fault-grad)
rtgs_cli_expect("fault: pruning_done with a wrong frame id on a tracking frame: the device reports it" 1
  "frame 20: pruning_done carries frame 21 but the device runs frame 20"
  ${VP} ${FAULTRUN} --set fault.corrupt_flag=pruning_done --set fault.corrupt_flag_frame=20 run --frames 2 --size 64x48 --out ${RUNOUT}/fault-prune)
rtgs_cli_expect("fault: a DRAM range that answers with errors stops the run with the failed access" 1
  "at 0x100000 failed: TLM_GENERIC_ERROR_RESPONSE"
  ${VP} ${FAULTRUN} --set l2.size_kb=256 --set fault.dram_error_addr=1048576 --set fault.dram_error_bytes=65536 run --frames 2 --size 64x48 --out ${RUNOUT}/fault-dram)
rtgs_cli_expect("bad input: --set fault.dram_error_addr outside the DRAM" 2
  "fault.dram_error_addr \\+ fault.dram_error_bytes .* must lie inside the DRAM"
  ${VP} --set fault.dram_error_addr=2000000000 run --frames 1)
rtgs_cli_expect("bad input: --set an unknown fault.corrupt_flag" 2
  "fault.corrupt_flag': unknown value 'bogus'" ${VP} --set fault.corrupt_flag=bogus run --frames 1)
rtgs_cli_test("--trace-mmio: the driver's doorbell, the device's states and the flags, in order and deterministic"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/trace_mmio.sh ${VP} ${RUNOUT}/trace-mmio REGEX "ok: [0-9]+ lines")
rtgs_cli_test("bad input: --trace-mmio into a missing folder names it, writes nothing"
  COMMAND bash -c "rm -rf ${RUNOUT}/tm-bad && bash ${EXPECT} 2 'cannot write the mmio trace .*/no-such-dir/t.txt' $<TARGET_FILE:rtgs-vp> run --out ${RUNOUT}/tm-bad --trace-mmio ${RUNOUT}/no-such-dir/t.txt --frames 1 && test ! -e ${RUNOUT}/tm-bad && echo nothing-written"
  REGEX "nothing-written")
rtgs_cli_expect("bad input: --trace-mmio with the functional engine" 2 "--trace-mmio traces the device's registers: it needs --engine platform"
  ${VP} run --engine functional --trace-mmio ${RUNOUT}/x.trace --frames 1 --out ${RUNOUT}/x)
rtgs_cli_expect("a flag timeout shorter than an iteration: the driver's timeout says so, not 'device error code 0'" 1
  "the driver timed out: no progress within 2 us of simulated time .* is sim.flag_timeout_us \\(0.5 us\\) shorter than an iteration"
  ${VP} --quiet --set sim.flag_timeout_us=0.5 --set slam.init_iters=3 run --frames 1 --size 64x48 --out ${RUNOUT}/t05)
rtgs_cli_expect("run: missing dataset folder names it" 2 "no-such-seq" ${VP} run --dataset ${RUNOUT}/no-such-seq --out ${RUNOUT}/x)
rtgs_cli_test("run --init-map: a cached frame-0 map tracks like the initialising run"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/init_map.sh ${VP} ${RUNOUT}/init-map REGEX "ok: the cached")
rtgs_cli_expect("run --seed with --dataset is an error" 2 "--seed applies to the built-in scene" ${VP} run --dataset ${RUNOUT}/no-such-seq --seed 3 --out ${RUNOUT}/x)
rtgs_cli_expect("run --init-map: a missing PLY is named" 2 "--init-map: PLY '.*no-such.ply'" ${VP} run --frames 2 --init-map ${RUNOUT}/no-such.ply --out ${RUNOUT}/x)
rtgs_cli_expect("run --init-map: an SH degree other than the configuration's is an error" 2 "SH degree 0.*wants SH degree 3"
  ${VP} --set gs.sh_degree=3 run --frames 2 --init-map ${CMAKE_CURRENT_SOURCE_DIR}/data/two_gaussians.ply --out ${RUNOUT}/x)
rtgs_cli_expect("run: bad intrinsics" 2 "intrinsics" ${VP} run --dataset ${GOUT}/tum --intrinsics 1,2,3 --out ${RUNOUT}/x)

rtgs_cli_test("a TUM-layout sequence keeps --algo rtgs within the issue-18 budget of --algo baseline (single runs)"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/must_hold.sh ${VP} ${RUNOUT}/must-hold REGEX "ok: TUM-layout sequence")

rtgs_cli_test("run --fast-forward 2: the same SLAM, frames 0-1 without unit simulation, frame 2 simulated"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fast_forward.sh ${VP} ${RUNOUT}/fast-forward REGEX "fast-forward ok")
rtgs_cli_expect("run: --fast-forward needs the platform engine" 2 "--fast-forward skips the units' simulation: it needs --engine platform"
  ${VP} run --engine functional --fast-forward 1 --frames 2 --out ${RUNOUT}/x)

# ---- determinism and Ctrl-C (issue 8) -------------------------------------------------------
foreach(engine functional platform)
  rtgs_cli_test("run is deterministic across runs, 1 vs 2 host threads and with a VCD or a timeline: ${engine} engine"
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/determinism.sh ${VP} ${RUNOUT}/determinism-${engine} ${engine} ${TINY}
    REGEX "ok: ${engine}: [35] runs")
  rtgs_cli_test("run: SIGINT stops at a frame boundary, exit 130, report/trajectory/map written: ${engine} engine"
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sigint.sh ${VP} ${RUNOUT}/sigint-${engine} --engine ${engine}
            --frames 400 --size 64x48 --set slam.init_iters=40 --set slam.mapping_iters=10 --set slam.tracking_iters=40
    REGEX "ok: interrupted after")
endforeach()

rtgs_cli_test("run --compare: the paper's comparison (RTGS vs the edge GPU with the base algorithm) and the same-algorithm ratio, labelled in report.json and report.html; bad references exit 2"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/compare.sh ${VP} ${RUNOUT}/compare)

# ---- bad input (docs/bad-input.md) ----------------------------------------------------------
# bad_input_data.sh writes every malformed input at test time (fixture rtgs_bad_input); each
# rtgs_bad(name code regex cmd...) requires exit `code` and a message matching `regex`.
set(BAD ${CMAKE_CURRENT_BINARY_DIR}/bad)
add_test(NAME "e2e: bad input: write the malformed inputs"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_data.sh ${VP} ${BAD})
set_tests_properties("e2e: bad input: write the malformed inputs" PROPERTIES LABELS e2e
  ENVIRONMENT "${RTGS_TEST_ENV}" TIMEOUT 120 FIXTURES_SETUP rtgs_bad_input)
function(rtgs_bad name code regex)
  rtgs_cli_expect("bad input: ${name}" ${code} "${regex}" ${ARGN})
  set_tests_properties("e2e: bad input: ${name}" PROPERTIES FIXTURES_REQUIRED rtgs_bad_input TIMEOUT 60)
endfunction()
set(BK --intrinsics 51.2,51.2,31.5,23.5)
set(QUICK --frames 3 --set slam.init_iters=5 --set slam.mapping_iters=2 --set slam.tracking_iters=5)
# rtgs_bad_run(name code regex case [args...]): rtgs-vp run --dataset BAD/case (functional engine).
function(rtgs_bad_run name code regex case)
  rtgs_bad("${name}" ${code} "${regex}" ${VP} --quiet run --dataset ${BAD}/${case} ${BK} ${QUICK}
    --engine functional --out ${BAD}/out/${case} ${ARGN})
endfunction()

# TUM layout
rtgs_bad_run("TUM: truncated colour PNG" 2 "tum-truncated-rgb/rgb/0.000000.png: truncated PNG" tum-truncated-rgb)
rtgs_bad_run("TUM: colour file is not an image" 2 "0.000000.png: unreadable or corrupt image" tum-garbage-rgb)
rtgs_bad_run("TUM: empty colour file" 2 "0.000000.png: image file is empty" tum-empty-rgb)
rtgs_bad_run("TUM: missing depth file" 2 "depth.txt:5: listed image .*/depth/0.033333.png does not exist" tum-missing-depth)
rtgs_bad_run("TUM: 8-bit colour PNG as depth" 2 "depth image must be 16-bit single-channel, got 8-bit 3-channel" tum-depth-8bit)
rtgs_bad_run("TUM: depth of another size" 2 "0.000000.png: depth image is 32x24 but the colour image is 64x48" tum-depth-wrong-size)
rtgs_bad_run("TUM: garbage line in rgb.txt" 2 "rgb.txt:5: expected 2 fields \\(timestamp path\\), got 3 in 'garbage line here'" tum-rgb-garbage-line)
rtgs_bad_run("TUM: binary rgb.txt" 2 "rgb.txt:1: expected 2 fields" tum-rgb-binary)
rtgs_bad_run("TUM: non-numeric time stamp in rgb.txt" 2 "rgb.txt:5: timestamp '0.03x3' is not a number" tum-rgb-bad-timestamp)
rtgs_bad_run("TUM: rgb.txt lists a missing image" 2 "rgb.txt:6: listed image .*nothere.png does not exist" tum-rgb-listed-missing)
rtgs_bad_run("TUM: rgb.txt lists nothing" 2 "rgb.txt: lists no colour images \\(empty sequence\\)" tum-rgb-empty)
rtgs_bad_run("TUM: rgb.txt is a folder" 2 "rgb.txt: list file is a folder, not a file" tum-no-rgb-txt --format tum)
rtgs_bad_run("TUM: no depth.txt" 2 "depth.txt: missing list file" tum-no-depth-txt)
rtgs_bad_run("TUM: time stamps never associate" 2 "rgb.txt: no colour time stamp associates .*\\(zero frames\\)" tum-unassociated)
rtgs_bad_run("TUM: non-numeric time stamp in groundtruth.txt" 2 "groundtruth.txt:5: timestamp 'abc' is not a number" tum-gt-bad-timestamp)
rtgs_bad_run("TUM: NaN in groundtruth.txt" 2 "groundtruth.txt:4: ty 'nan' is not finite" tum-gt-nan)
rtgs_bad_run("TUM: short groundtruth.txt line" 2 "groundtruth.txt:6: expected 8 fields .*got 7" tum-gt-short-line)
rtgs_bad_run("TUM: zero quaternion in groundtruth.txt" 2 "groundtruth.txt:4: quaternion \\(0, 0, 0, 0\\) has norm 0: cannot be normalised" tum-gt-zero-quaternion)
rtgs_bad_run("TUM: groundtruth.txt without poses" 2 "groundtruth.txt: present but lists no poses" tum-gt-empty)
rtgs_bad("TUM: unknown camera without --intrinsics" 2 "unknown TUM camera .*pass the intrinsics fx,fy,cx,cy explicitly"
  ${VP} --quiet run --dataset ${BAD}/base-tum --out ${BAD}/out/no-intrinsics)
rtgs_bad_run("empty folder" 2 "empty-folder: cannot detect the dataset format" empty-folder)
rtgs_bad_run("dataset is a file" 2 "a-file: dataset folder is not a folder" a-file)
rtgs_bad_run("--format replica on a TUM folder" 2 "results: Replica results folder does not exist" base-tum --format replica)
# Frames that fail after the run started: exit 2 naming the file, report of the frames before it.
foreach(engine functional platform)
  rtgs_cli_test("bad input: TUM: truncated PNG at frame 2 keeps the report of frames 0-1: ${engine} engine"
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/partial_report.sh ${VP} ${BAD}/tum-truncated-rgb-later
            ${BAD}/out/partial-${engine} 2 ${engine} ${BK} ${QUICK}
    REGEX "ok: exit 2 at frame 2")
  set_tests_properties("e2e: bad input: TUM: truncated PNG at frame 2 keeps the report of frames 0-1: ${engine} engine"
    PROPERTIES FIXTURES_REQUIRED rtgs_bad_input TIMEOUT 60)
endforeach()
rtgs_bad_run("TUM: depth of another size at frame 2" 2 "stopped at frame 2. report, trajectory and map of the 2 frames before it written" tum-depth-wrong-size-later)
rtgs_bad_run("TUM: colour of another size at frame 1" 2 "0.033333.png: colour image is 32x24 \\(3 channels\\) but the intrinsics are for 64x48" tum-rgb-wrong-size-later)

# Replica layout
rtgs_bad_run("Replica: NaN in traj.txt" 2 "traj.txt:2: matrix element \\(0,3\\) 'nan' is not finite" rep-traj-nan)
rtgs_bad_run("Replica: fewer poses than frames" 2 "traj.txt: has 1 poses but .*results holds 3 frames" rep-traj-short)
rtgs_bad_run("Replica: traj.txt line of 15 numbers" 2 "traj.txt:3: expected 16 fields .*got 15" rep-traj-15-fields)
rtgs_bad_run("Replica: matrix that is not a rotation" 2 "traj.txt:1: rotation block is not a rotation" rep-traj-not-rotation)
rtgs_bad_run("Replica: last matrix row not 0 0 0 1" 2 "traj.txt:1: last matrix row is not 0 0 0 1" rep-traj-bad-last-row)
rtgs_bad_run("Replica: no traj.txt" 2 "traj.txt: missing trajectory file" rep-no-traj --format replica)
rtgs_bad_run("Replica: empty results folder" 2 "results: holds no frameNNNNNN.jpg images \\(empty sequence\\)" rep-empty-results)
rtgs_bad_run("Replica: truncated JPEG" 2 "frame000000.jpg: truncated JPEG \\(no end-of-image marker\\)" rep-truncated-jpg)
rtgs_bad_run("Replica: truncated JPEG at frame 2" 2 "stopped at frame 2. report, trajectory and map of the 2 frames before it written" rep-truncated-jpg-later)
rtgs_bad_run("Replica: missing depth image" 2 "depth000001.png: missing depth image for .*frame000001.jpg" rep-missing-depth)
rtgs_bad_run("Replica: JPEG as depth" 2 "depth000000.png: depth image must be 16-bit single-channel" rep-depth-jpg)

# PLY maps (render --golden; the platform render reads them the same way)
set(RARGS --pose 0,0,0,0,0,0,1 --intrinsics 100,100,31.5,23.5 --size 64x48 --out ${BAD}/out/r.png)
function(rtgs_bad_ply name regex file)
  rtgs_bad("PLY: ${name}" 2 "PLY '.*${file}': ${regex}" ${VP} render --golden --ply ${BAD}/ply/${file} ${RARGS})
endfunction()
rtgs_bad_ply("empty file" "not a PLY file \\(missing 'ply' magic line\\)" empty.ply)
rtgs_bad_ply("wrong magic" "not a PLY file" not-ply.ply)
rtgs_bad_ply("random bytes" "not a PLY file" random.ply)
rtgs_bad_ply("no end_header" "no end_header \\(file ends inside the header\\)" no-end-header.ply)
rtgs_bad_ply("fewer vertices than declared" "truncated body: expected 3 vertices, only 2 complete" truncated-ascii.ply)
rtgs_bad_ply("huge vertex count" "truncated body: expected 4000000000 vertices \\(68 bytes each\\), only 2 complete" huge-count.ply)
rtgs_bad_ply("missing property" "missing required vertex properties: opacity" missing-opacity.ply)
rtgs_bad_ply("big endian" "unsupported format 'binary_big_endian'" big-endian.ply)
rtgs_bad_ply("NaN value" "vertex 0 property 'x' is not a finite float \\(nan\\)" nan.ply)
rtgs_bad_ply("non-numeric value" "vertex 0 property 'ny': non-numeric value 'zz'" non-numeric.ply)
rtgs_bad_ply("bad element count" "bad element count '2x' for element 'vertex'" bad-count.ply)
rtgs_bad_ply("unknown type" "unknown property type 'float128'" bad-type.ply)
rtgs_bad_ply("a folder" "read error \\(" folder.ply)
rtgs_bad("PLY: platform render of a malformed PLY" 2 "PLY '.*truncated-ascii.ply': truncated body"
  ${VP} render --ply ${BAD}/ply/truncated-ascii.ply ${RARGS})

# Configuration files
function(rtgs_bad_config name regex file)
  rtgs_bad("config: ${name}" 2 "${regex}" ${VP} --config ${BAD}/config/${file} --dump-config)
endfunction()
rtgs_bad_config("YAML syntax error" "syntax.yaml:4: malformed YAML/JSON: end of sequence flow not found" syntax.yaml)
rtgs_bad_config("JSON syntax error" "syntax.json:2: malformed YAML/JSON: end of map flow not found" syntax.json)
rtgs_bad_config("unknown key" "unknown-key.yaml:3: unknown configuration key 're.bogus'. keys nearby: re.count" unknown-key.yaml)
rtgs_bad_config("out-of-range value" "out-of-range.yaml:2: configuration key 're.count': out-of-range value '5000' \\(allowed: an integer in \\[1, 1024\\]\\)" out-of-range.yaml)
rtgs_bad_config("wrong type (JSON)" "wrong-type.json:1: configuration key 'l2.ways': non-integer value 'many'" wrong-type.json)
rtgs_bad_config("list value" "list-value.yaml:2: configuration key 're.count' must be a scalar, not a list" list-value.yaml)
rtgs_bad_config("key without value" "no-value.yaml:2: configuration key 're.count' has no value" no-value.yaml)
rtgs_bad_config("self-referencing alias" "self-alias.yaml:2: unknown configuration key 're.y' \\(keys are section.name. nothing nests deeper\\)" self-alias.yaml)
rtgs_bad_config("top level not a map" "scalar.yaml: top level must be a map of sections/keys" scalar.yaml)
rtgs_bad_config("cross-key check" "tile.size \\(16\\) must be a multiple of tile.subtile \\(3\\)" cross-key.yaml)
rtgs_bad_config("random bytes" "random.yaml:[0-9]+: malformed YAML/JSON" random.yaml)
rtgs_bad("config: a folder" 2 "--config: File is actually a directory" ${VP} --config ${BAD}/config --dump-config)
rtgs_cli_test("bad input: config: an empty file means the defaults" COMMAND ${VP} --config ${BAD}/config/empty.yaml --dump-config REGEX "alpha_cycles: 12")
set_tests_properties("e2e: bad input: config: an empty file means the defaults" PROPERTIES FIXTURES_REQUIRED rtgs_bad_input)

# --set values
rtgs_cli_expect("bad input: --set non-integer" 2 "configuration key 're.count': non-integer value '1.5' \\(allowed: an integer in \\[1, 1024\\]\\)" ${VP} --set re.count=1.5)
rtgs_cli_expect("bad input: --set empty value" 2 "configuration key 're.count': empty value ''" ${VP} --set re.count=)
rtgs_cli_expect("bad input: --set integer overflow" 2 "'re.count': out-of-range value '99999999999999999999'" ${VP} --set re.count=99999999999999999999)
rtgs_cli_expect("bad input: --set non-numeric real" 2 "'dram.peak_gbps': non-numeric value 'fast' \\(allowed: a number in \\[0.1, 10000\\]\\)" ${VP} --set dram.peak_gbps=fast)
rtgs_cli_expect("bad input: --set NaN" 2 "'dram.peak_gbps': non-finite value 'nan'" ${VP} --set dram.peak_gbps=nan)
rtgs_cli_expect("bad input: --set real underflow" 2 "'dram.peak_gbps': out-of-range value '1e-400'" ${VP} --set dram.peak_gbps=1e-400)
rtgs_cli_expect("bad input: --set non-boolean" 2 "'tech.gmu': non-boolean value 'maybe' \\(allowed: true or false\\)" ${VP} --set tech.gmu=maybe)
rtgs_cli_expect("bad input: --set unknown enum value" 2 "'algo.prune_scope': unknown value 'all' \\(allowed: one of frame\\|tracking\\|map\\)" ${VP} --set algo.prune_scope=all)
rtgs_cli_expect("bad input: --set a buffer size of 0" 2 "configuration key 're.rb_buffer_kb': out-of-range value '0' \\(allowed: an integer in \\[1, 4096\\]\\)" ${VP} --set re.rb_buffer_kb=0)
rtgs_cli_expect("bad input: --set a pixel buffer smaller than one pixel per RE" 2 "re.pixel_buffer_kb gives each of its units 64 B, less than one pixel's state \\(re.pixel_state_bytes\\) \\(72 B\\)" ${VP} --set re.pixel_buffer_kb=1)
rtgs_cli_expect("bad input: --set a 3D buffer smaller than one Gaussian per PE" 2 "pe.buffer3d_kb gives each of its units 16 B, less than one Gaussian's position, scale and rotation \\(40 B\\)" ${VP} --set pe.count=64 --set pe.buffer3d_kb=1)
rtgs_cli_expect("bad input: --set an unknown fragment rule" 2 "'re.fragment_rule': unknown value 'pixel' \\(allowed: one of footprint\\|subtile_list\\|tile_list\\)" ${VP} --set re.fragment_rule=pixel)
rtgs_cli_expect("bad input: --set without key" 2 "malformed override '=5': expected key=value" ${VP} --set =5)
rtgs_cli_expect("bad input: --set cross-key check" 2 "tile.size \\(16\\) must be a multiple of tile.subtile \\(3\\)" ${VP} --set tile.subtile=3)
rtgs_cli_expect("bad input: --set wsu.count other than re.count" 2 "wsu.count \\(3\\) must equal re.count \\(16\\)" ${VP} --set wsu.count=3 --dump-config)
# One WSU per RE: setting re.count alone is enough (the shipped sweep example sets re.count: [8, 16]).
rtgs_cli_test("run: re.count=8 alone gives 8 REs with their WSUs (wsu.count follows re.count)"
  COMMAND ${VP} run --frames 2 --size 64x48 --set slam.init_iters=5 --set re.count=8 --out ${CMAKE_CURRENT_BINARY_DIR}/re-count-8
  REGEX "frame 2/2")
rtgs_cli_expect("bad input: --set poll backoff below the poll interval" 2 "sim.poll_max_interval_ns \\(100\\) must not be below sim.poll_interval_ns \\(200\\)" ${VP} --set sim.poll_max_interval_ns=100)

# Strings of the command line: pose, intrinsics, size, depth scale, format
set(PLYARGS render --golden --ply ${PLY2} --out ${ROUT}/x.png)
rtgs_cli_expect("bad input: --pose non-numeric" 2 "--pose: 'a' is not a finite number" ${VP} ${PLYARGS} --pose a,0,0,0,0,0,1 --intrinsics 100,100,31.5,23.5 --size 64x48)
rtgs_cli_expect("bad input: --pose NaN" 2 "--pose: 'nan' is not a finite number" ${VP} ${PLYARGS} --pose 0,nan,0,0,0,0,1 --intrinsics 100,100,31.5,23.5 --size 64x48)
rtgs_cli_expect("bad input: --pose empty field" 2 "--pose: '' is not a finite number" ${VP} ${PLYARGS} --pose 0,,0,0,0,0,1 --intrinsics 100,100,31.5,23.5 --size 64x48)
rtgs_cli_expect("bad input: --pose quaternion too large" 2 "--pose: the quaternion qx,qy,qz,qw is too large to normalise" ${VP} ${PLYARGS} --pose 0,0,0,1e200,0,0,1e200 --intrinsics 100,100,31.5,23.5 --size 64x48)
rtgs_cli_expect("bad input: --intrinsics fx 0" 2 "--intrinsics: fx and fy must be positive" ${VP} ${PLYARGS} --pose 0,0,0,0,0,0,1 --intrinsics 0,100,31.5,23.5 --size 64x48)
rtgs_cli_expect("bad input: --intrinsics 5 numbers" 2 "--intrinsics: expected 4 comma-separated numbers, got 5" ${VP} ${PLYARGS} --pose 0,0,0,0,0,0,1 --intrinsics 1,100,100,31.5,23.5 --size 64x48)
rtgs_cli_expect("bad input: --size too large" 2 "--size: '99999x48' is not WxH with 1..16384 pixels per side" ${VP} ${PLYARGS} --pose 0,0,0,0,0,0,1 --intrinsics 100,100,31.5,23.5 --size 99999x48)
rtgs_cli_expect("bad input: run --size WxHxD" 2 "--size: '64x48x2' is not WxH" ${VP} run --size 64x48x2)
rtgs_bad("run --intrinsics NaN" 2 "intrinsics 'nan,1,2,3': fx = 'nan' is not a finite number"
  ${VP} run --dataset ${BAD}/base-tum --intrinsics nan,1,2,3 --out ${BAD}/out/k1)
rtgs_bad("run --intrinsics fx 0" 2 "intrinsics '0,1,2,3': fx must be > 0"
  ${VP} run --dataset ${BAD}/base-tum --intrinsics 0,1,2,3 --out ${BAD}/out/k2)
rtgs_bad_run("run --depth-scale negative" 2 "depth scale '-5': expected one finite number > 0" base-tum --depth-scale -5)
rtgs_bad_run("run --depth-scale non-numeric" 2 "depth scale 'abc': expected one finite number > 0" base-tum --depth-scale abc)
rtgs_bad_run("run --format unknown" 2 "dataset format 'kitti': expected auto, tum, replica or synthetic" base-tum --format kitti)

# Command-line arguments
rtgs_cli_expect("bad input: unknown option" 2 "The following argument was not expected: --bogus" ${VP} --bogus)
rtgs_cli_expect("bad input: unknown subcommand" 2 "The following argument was not expected: frobnicate" ${VP} frobnicate)
rtgs_cli_expect("bad input: non-numeric --frames" 2 "--frames: Value abc not in range" ${VP} run --frames abc)
rtgs_cli_expect("bad input: --stride 0" 2 "--stride: Value 0 not in range 1 to 100000" ${VP} run --stride 0)
rtgs_cli_expect("bad input: unknown --engine" 2 "--engine: gpu not in \\{platform,functional\\}" ${VP} run --engine gpu)
rtgs_cli_expect("bad input: unknown --hw preset" 2 "--hw: fast not in \\{rtgs,baseline" ${VP} --hw fast)
rtgs_cli_expect("bad input: render without --ply" 2 "--ply is required" ${VP} render --golden)
rtgs_cli_expect("bad input: --config without a file" 2 "--config: 1 required TEXT:FILE missing" ${VP} --config)
rtgs_cli_expect("bad input: unwritable --out of run" 2 "cannot create output folder '/proc/rtgs-vp-no'" ${VP} run --out /proc/rtgs-vp-no)
rtgs_cli_expect("bad input: unwritable --log-file" 2 "Failed opening file /proc/rtgs-vp-no.log for writing" ${VP} --log-file /proc/rtgs-vp-no.log --dump-config)
rtgs_cli_expect("bad input: unwritable --vcd (smoke)" 1 "cannot create VCD file '/proc/rtgs-vp-no/x.vcd'" ${VP} --vcd /proc/rtgs-vp-no/x.vcd smoke --frames 1)
rtgs_cli_expect("bad input: unwritable --vcd (run)" 1 "run: error: cannot create VCD file" ${VP} --vcd /proc/rtgs-vp-no/x.vcd run --frames 1 --size 16x12 --out ${RUNOUT}/vcd-bad)
rtgs_cli_expect("bad input: unwritable --vcd (render)" 1 "cannot create VCD file" ${VP} --vcd /proc/rtgs-vp-no/x.vcd render --ply ${PLY2} --pose 0,0,0,0,0,0,1 --intrinsics 100,100,31.5,23.5 --size 64x48 --out ${ROUT}/x.png)
rtgs_cli_expect("bad input: unwritable gen-scene --out" 1 "gen-scene: error: /proc/rtgs-vp-no: cannot create folder" ${VP} gen-scene --out /proc/rtgs-vp-no --frames 1 --size 8x8)

# The benchmark pipeline on tiny inputs (scripts/bench.sh --quick without the build step).
rtgs_cli_test("bench --quick runs every group and writes results, plots and the page"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_quick.sh ${VP} ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/bench-quick
  REGEX "bench quick ok")

// rtgs-vp: the RTGS virtual platform binary. Subcommands: run (SLAM on a sequence),
// render (one image), gen-scene (write the built-in scene), smoke (platform self-check), sweep,
// serve (the SoC for a driver in its own process, over a Unix socket).
#include <cstdio>
#include <cstdlib>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <systemc>  // declares sc_main with C linkage
#include <fmt/format.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "rtgs/dataset/imgio.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <fstream>
#include <cmath>

#include "cli_parse.hpp"
#include "rtgs/common/config.hpp"
#include "rtgs/dataset/synthetic.hpp"
#include "rtgs/golden/ply.hpp"
#include "rtgs/golden/rasterizer.hpp"
#include "rtgs/golden/se3.hpp"
#include "rtgs/common/log.hpp"
#include "rtgs/common/version.hpp"
#include "rtgs/platform/sim.hpp"
#include "rtgs/soc/render_run.hpp"
#include "rtgs/soc/selftest.hpp"
#include "rtgs/soc/serve.hpp"
#include "rtgs/soc/tracer.hpp"
#include "rtgs/soc/slam_run.hpp"
#include "rtgs/soc/sweep.hpp"

namespace {

struct RenderArgs {
  bool golden = false;
  std::string ply, pose, intrinsics, size, out, depth_out, stats_out;
};

// Exit codes: 0 success, 1 runtime failure, 2 bad usage / bad input, 130 interrupted (run).
constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;

struct Global {
  std::string config_file;
  std::vector<std::string> sets;
  std::string hw, algo;
  std::string log_spec;
  std::string log_file;
  bool dump_config = false;
  bool quiet = false;
};

bool write_image(const std::string& path, const cv::Mat& img) {
  bool ok = false;
  try {
    ok = rtgs::imgio::imwrite(path, img);
  } catch (const rtgs::imgio::Error& e) {
    std::fprintf(stderr, "rtgs-vp: error: cannot write '%s': %s\n", path.c_str(), e.what());
    return false;
  }
  if (!ok) std::fprintf(stderr, "rtgs-vp: error: cannot write image '%s' (unknown extension or unwritable path)\n", path.c_str());
  return ok;
}


int render_cmd(const RenderArgs& a, const rtgs::Config& cfg, const std::string& vcd, const std::string& trace) {
  namespace g = rtgs::golden;
  std::array<double, 7> pose{};
  std::array<double, 4> K{};
  std::array<int, 2> wh{};
  try {
    pose = rtgs::cli::parse_pose("--pose", a.pose);
    K = rtgs::cli::parse_pinhole("--intrinsics", a.intrinsics);
    wh = rtgs::cli::parse_size("--size", a.size);
  } catch (const rtgs::cli::ArgError& e) {
    std::fprintf(stderr, "rtgs-vp render: error: %s\n", e.what());
    return kExitUsage;
  }
  g::GaussianMap<float> map;
  try {
    map = g::read_ply(a.ply);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rtgs-vp render: error: %s\n", e.what());
    return kExitUsage;
  }
  g::Camera<float> cam;
  cam.width = wh[0];
  cam.height = wh[1];
  cam.fx = float(K[0]);
  cam.fy = float(K[1]);
  cam.cx = float(K[2]);
  cam.cy = float(K[3]);
  cam.set_T_cw(g::T_cw_from_tum<double>(pose[0], pose[1], pose[2], pose[3], pose[4], pose[5], pose[6]).cast<float>());
  g::RasterSettings rs;
  rs.tile = cfg.tile.size;
  rs.subtile = cfg.tile.subtile;
  rs.threads = cfg.sim.threads;
  const auto t0 = std::chrono::steady_clock::now();
  g::ForwardResult<float> f;
  size_t visible = 0, intersections = 0;
  rtgs::soc::RenderRunResult pr;
  if (a.golden) {
    const auto p = g::preprocess(map, cam, rs);
    const auto bins = g::bin(p, cam, rs);
    f = g::forward(p, bins, cam, rs);
    visible = size_t(std::count_if(p.radius.begin(), p.radius.end(), [](int r) { return r > 0; }));
    intersections = bins.num_intersections();
  } else {
    pr = rtgs::soc::run_platform_render(cfg, map, cam, vcd, trace);
    if (!pr.error.empty()) {
      std::fprintf(stderr, "rtgs-vp render: error: %s\n", pr.error.c_str());
      return kExitRuntime;
    }
    f.color = pr.color;
    f.depth = pr.depth;
    intersections = pr.record.intersections;
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  cv::Mat rgb(cam.height, cam.width, CV_8UC3);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const float v = std::clamp(f.color.at(c, y, x), 0.f, 1.f);
        rgb.at<cv::Vec3b>(y, x)[2 - c] = uint8_t(std::lround(v * 255.f));  // OpenCV is BGR
      }
  if (!write_image(a.out, rgb)) return kExitRuntime;
  if (!a.depth_out.empty()) {
    cv::Mat d(cam.height, cam.width, CV_16UC1);
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x)
        d.at<uint16_t>(y, x) = uint16_t(std::clamp(std::lround(double(f.depth.at(0, y, x)) * 5000.0), 0L, 65535L));
    if (!write_image(a.depth_out, d)) return kExitRuntime;
  }
  if (a.golden) {
    uint64_t frags = 0;
    for (uint32_t v : f.visited) frags += v;
    std::printf("rtgs-vp render --golden: %zu Gaussians (%zu visible), %zu tile intersections, %llu fragments, %.1f ms host\n",
                map.size(), visible, intersections, (unsigned long long)frags, ms);
  } else {
    const auto& c = pr.record.cycles;
    const double mhz = cfg.clock.freq_mhz;
    std::printf("rtgs-vp render (platform): %zu Gaussians, %zu tile intersections, %llu fragments, %.1f ms host\n",
                map.size(), intersections, (unsigned long long)pr.record.fragments_visited, ms);
    std::printf("  modelled: rendering engines %llu cycles (%.3f ms at %.0f MHz), total %llu cycles\n",
                (unsigned long long)c.re, double(c.re) / mhz / 1e3, mhz, (unsigned long long)c.total);
    std::printf("  SM stand-in: preprocess %.3f ms, sort %.3f ms; DRAM traffic %llu bytes; hit rates GSC %.1f %%, L2 %.1f %%\n",
                pr.sm_preprocess_ns / 1e6, pr.sm_sort_ns / 1e6, (unsigned long long)pr.dram_bytes, 100 * pr.gsc_hit_rate,
                100 * pr.l2_hit_rate);
    std::string busy;
    for (size_t i = 0; i < pr.re_busy_cycles.size(); ++i)
      busy += fmt::format("{}{}", i ? " " : "", pr.re_busy_cycles[i]);
    std::printf("  per-RE busy cycles: %s\n", busy.c_str());
    const auto& u = pr.units;
    std::printf("  workload imbalance: lane idle %.1f %%, RE load spread %.1f %%; energy %.3g J\n",
                100 * u["workload_imbalance"]["lane_idle_fraction"].get<double>(),
                100 * u["workload_imbalance"]["re_load_spread"].get<double>(), u["energy"]["total_j"].get<double>());
    if (!a.stats_out.empty()) {
      std::ofstream os(a.stats_out);
      if (!os) {
        std::fprintf(stderr, "rtgs-vp render: error: cannot write '%s'\n", a.stats_out.c_str());
        return kExitRuntime;
      }
      os << u.dump(2) << "\n";
    }
  }
  std::printf("  wrote %s%s%s\n", a.out.c_str(), a.depth_out.empty() ? "" : " and ", a.depth_out.c_str());
  return 0;
}

}  // namespace

// libsystemc provides main() and calls sc_main().
int sc_main(int argc, char** argv) {
#if defined(__GLIBC__)
  // Host allocator: the rasterizer's and the models' per-iteration buffers (up to MBs) are
  // freed and allocated again every iteration. Keep glibc from handing them back to the kernel
  // each time (heap trim / munmap: page faults and cross-CPU TLB shootdowns, which also stall
  // the other host thread); both engines run with it. Peak memory is unchanged.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
  CLI::App app{"rtgs-vp " RTGS_VP_VERSION
               " - SystemC/TLM-2.0 virtual platform of the RTGS 3DGS-SLAM accelerator (MICRO '25).\n"
               "Configuration: defaults from the paper, --config FILE (YAML/JSON), then --set key=value.\n"
               "See --dump-config for every key."};
  app.set_version_flag("--version", std::string("rtgs-vp ") + RTGS_VP_VERSION + " (built against " +
                                        rtgs::platform::systemc_version() + ")");
  app.require_subcommand(0, 1);
  app.fallthrough();

  Global g;
  app.add_option("--config", g.config_file, "YAML or JSON configuration file")->check(CLI::ExistingFile);
  app.add_option("--set", g.sets, "override one configuration key, e.g. --set re.alpha_cycles=12 (repeatable)")
      ->take_all();
  app.add_option("--hw", g.hw,
                 "hardware preset: rtgs (all techniques on), baseline (all off) or edge-gpu (no offload: the SM "
                 "stand-in renders and backpropagates itself, the edge-GPU reference)")
      ->check(CLI::IsMember({"rtgs", "baseline", "edge-gpu"}));
  app.add_option("--algo", g.algo, "algorithm preset: rtgs (pruning + downsampling) or baseline")
      ->check(CLI::IsMember({"rtgs", "baseline"}));
  app.add_option("--log", g.log_spec, "log levels, e.g. info or rtgs=debug,dram=info (default: warn; see the README: which modules log)");
  app.add_option("--log-file", g.log_file, "also write the log to this file");
  app.add_flag("--dump-config", g.dump_config, "print the effective configuration as YAML and exit");
  bool config_markdown = false;
  app.add_flag("--config-reference", config_markdown,
               "print the configuration reference (every key, default, range) as Markdown and exit");
  app.add_flag("-q,--quiet", g.quiet, "no progress output");
  bool strict_protocol = false;
  app.add_flag("--strict-protocol", strict_protocol,
               "a protocol checker finding (a driver or firmware breaking the frame protocol) stops the run with an "
               "error (= --set sim.strict_protocol=true)");

  auto* run = app.add_subcommand("run", "run 3DGS-SLAM on an RGB-D sequence (TUM/Replica/built-in scene)");
  rtgs::soc::RunArgs rargs;
  std::string run_size;
  run->add_option("--dataset", rargs.dataset, "sequence folder (TUM or Replica layout); default: the built-in scene");
  run->add_option("--format", rargs.format, "auto, tum or replica (default auto)");
  run->add_option("--intrinsics", rargs.intrinsics, "fx,fy,cx,cy (overrides the dataset's)");
  run->add_option("--depth-scale", rargs.depth_scale, "raw depth units per metre (TUM 5000, Replica 6553.5)");
  run->add_option("--frames", rargs.frames, "first N frames (0: all)")->check(CLI::Range(0, 10000000));
  run->add_option("--stride", rargs.stride, "use every K-th frame")->check(CLI::Range(1, 100000));
  run->add_option("--size", run_size, "built-in scene size WxH (default 160x120)");
  auto* seed_opt =
      run->add_option("--seed", rargs.seed, "built-in scene seed: trajectory, textures and objects (default 1)");
  run->add_option("--init-map", rargs.init_map,
                  "3DGS PLY used as frame 0's map instead of its initialisation (e.g. the map.ply of a "
                  "--frames 1 run; the Gaussian optimiser starts fresh)");
  run->add_option("--engine", rargs.engine, "platform (modelled RTGS units, default) or functional (golden model alone)")
      ->check(CLI::IsMember({"platform", "functional"}));
  run->add_option("--out", rargs.out, "output folder (default: a fresh folder under runs/)");
  run->add_option("--compare", rargs.compare,
                  "the output folder of another platform run of the same sequence (repeatable): this run's "
                  "speed-up and energy efficiency against it in report.json and report.html, labelled (the "
                  "paper's comparison: this run --hw rtgs --algo rtgs, the other --hw edge-gpu --algo baseline)")
      ->take_all();
  run->add_option("--trace-mmio", rargs.trace_mmio,
                  "write every register access, device state change and flag-buffer write (simulated time, "
                  "initiator, register, value) to this file, one line each (docs/protocol.md, Register trace)");
  run->add_option("--timeline", rargs.timeline,
                  "write a Chrome trace-event JSON timeline of the run (open it in the Perfetto UI or "
                  "chrome://tracing; platform engine)");
  std::string timeline_frames;
  run->add_option("--timeline-frames", timeline_frames, "frames recorded into the timeline, A-B or A (default: all)");
  run->add_flag("--dry-run", rargs.dry_run,
                "check every input and argument (sequence, map, output folder, files to write) and stop before "
                "anything is simulated or written");
  run->add_option("--firmware", rargs.firmware,
                  "a firmware plug-in (lib.so) whose preprocess callback runs Steps 1-2 of the RTGS frames "
                  "(needs algo.adaptive_pruning=false; docs/firmware.md)");
  run->add_option("--fast-forward", rargs.fast_forward,
                  "run the first N frames without simulating the units (platform engine: the SoC, driver, SM "
                  "firmware and the arithmetic still run; no modelled cycles or energy for those frames; "
                  "default 0)")
      ->check(CLI::Range(size_t(0), size_t(100000000)));
  auto* sweep = app.add_subcommand("sweep", "run a design-space sweep: a YAML grid of configurations, one run per point");
  rtgs::soc::SweepArgs sargs;
  sweep->add_option("--grid", sargs.grid, "grid YAML: run: [args], set: {key: [values]}, hw: [...], algo: [...]");
  sweep->add_option("--out", sargs.out, "sweep folder (points/KEY/ per point, named by its arguments; sweep.csv, pareto.png, sweep.html)");
  sweep->add_option("--jobs", sargs.jobs, "points run at once (GNU parallel; default one per core)")->check(CLI::Range(0, 100000));
  sweep->add_option("--executor", sargs.executor, "parallel (GNU parallel, default) or slurm (one job array, returns at once)")
      ->check(CLI::IsMember({"parallel", "slurm"}));
  sweep->add_option("--sshlogin", sargs.sshlogin, "GNU parallel --sshlogin (repeatable; the hosts share the folder)");
  sweep->add_option("--partition", sargs.partition, "Slurm partition (sbatch --partition)");
  sweep->add_option("--time", sargs.time, "Slurm time limit per point (sbatch --time)");
  sweep->add_option("--cpus-per-task", sargs.cpus_per_task, "Slurm CPUs per point (default: the points' sim.threads)")
      ->check(CLI::Range(1, 1024));
  sweep->add_option("--mem", sargs.mem, "Slurm memory per point (sbatch --mem, e.g. 4G)");
  sweep->add_option("--max-running", sargs.max_running, "Slurm: at most this many points at once (the array's %N)")
      ->check(CLI::Range(1, 100000));
  sweep->add_option("--sbatch-arg", sargs.sbatch_args, "one more sbatch option, passed through (repeat it)");
  sweep->add_flag("!--no-collect-job", sargs.collect_job,
                  "Slurm: no dependent job that collects the sweep when the array ends (collect by hand)");
  sweep->add_flag("--dry-run", sargs.dry_run,
                  "list the grid's points and check each one's arguments (rtgs-vp run --dry-run); launch nothing, write nothing");
  sweep->add_option("--sample", sargs.sample, "run only N points of the grid, drawn by --sample-method (default lhs)")
      ->check(CLI::Range(size_t(1), size_t(100000)));
  sweep->add_option("--sample-seed", sargs.sample_seed, "the --sample draw's seed (default 1)");
  sweep->add_option("--sample-method", sargs.sample_method,
                    "lhs: a Latin hypercube over the axes (each axis' values covered evenly); random: uniform")
      ->check(CLI::IsMember({"lhs", "random"}));
  sweep->add_option("--collect", sargs.collect, "merge the points of this sweep folder into sweep.csv, pareto.png, sweep.html");
  auto* render = app.add_subcommand("render", "render one image of a PLY map at a pose");
  RenderArgs ra;
  render->add_flag("--golden", ra.golden, "render with the golden model alone (no SystemC); default: on the modelled Rendering Engines");
  render->add_option("--ply", ra.ply, "3DGS map (standard PLY layout)")->required();
  render->add_option("--pose", ra.pose, "camera-to-world pose tx,ty,tz,qx,qy,qz,qw (TUM order)")->required();
  render->add_option("--intrinsics", ra.intrinsics, "fx,fy,cx,cy in pixels")->required();
  render->add_option("--size", ra.size, "image size WxH")->required();
  render->add_option("--out", ra.out, "colour PNG to write")->required();
  render->add_option("--depth-out", ra.depth_out, "16-bit depth PNG to write (metres x 5000)");
  render->add_option("--stats-out", ra.stats_out, "per-unit statistics as JSON (platform render)");
  auto* gen = app.add_subcommand("gen-scene", "write the built-in synthetic RGB-D scene to disk");
  std::string gen_out, gen_format = "tum", gen_size = "320x240";
  int gen_frames = 60;
  uint64_t gen_seed = 1;
  gen->add_option("--out", gen_out, "output folder (created)")->required();
  gen->add_option("--format", gen_format, "tum or replica layout")->check(CLI::IsMember({"tum", "replica"}));
  gen->add_option("--frames", gen_frames, "number of frames (default 60)")->check(CLI::Range(1, 100000));
  gen->add_option("--size", gen_size, "image size WxH (default 320x240)");
  gen->add_option("--seed", gen_seed, "scene seed (default 1)");
  auto* smoke = app.add_subcommand(
      "smoke", "platform self-check: host driver, SM firmware and RTGS controller run the frame protocol "
               "over the router, L2 and DRAM (buffers are moved, nothing is rendered)");
  unsigned smoke_frames = 8;
  smoke->add_option("--frames", smoke_frames, "frames to run (default 8; every 4th is a keyframe)")
      ->check(CLI::Range(1, 100000));
  auto* serve = app.add_subcommand(
      "serve", "run the SoC for a driver in its own process: wait on a Unix socket for a client (rtgs_client.h) "
               "and carry out its register and memory accesses as the host CPU model (docs/serve.md)");
  rtgs::soc::ServeOptions sopt;
  serve->add_option("--socket", sopt.socket, "the socket's path (created; a stale socket there is replaced)")->required();
  serve->add_option("--clients", sopt.clients, "serve this many clients one after another, then exit (default 0: until Ctrl-C)")
      ->check(CLI::Range(0u, 1000000u));
  serve->add_option("--out", sopt.out, "folder for serve.json: the clients served and the protocol checker's findings");
  serve->add_option("--firmware", sopt.firmware,
                    "a firmware plug-in (lib.so, rtgs/firmware/rtgs_firmware.h) for the SMs' frame programs (default: built-in)");
  serve->add_option("--message-timeout", sopt.message_timeout_s,
                    "seconds (host time) within which a started message must be complete (default 10)")
      ->check(CLI::Range(0.1, 3600.0));
  std::string vcd, trace_pattern;
  app.add_option("--vcd", vcd, "write a VCD waveform of the run to this file");
  bool vcd_fifo_peaks = false;
  app.add_flag("--vcd-fifo-peaks", vcd_fifo_peaks,
               "VCD: show FIFO hand-offs that come and go within one time step as 1 ps pulses (adds events "
               "that can reorder simultaneous wake-ups: the run may then differ from one without the VCD)");
  app.add_option("--trace", trace_pattern, "comma list of globs selecting VCD signals (default: all)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitUsage;
  }
  // RTGS_GOLDEN_ISA limits the golden kernels' SIMD build (results are identical; for timing).
  if (const char* isa = std::getenv("RTGS_GOLDEN_ISA"); isa && !rtgs::golden::raster_limit_kernel_isa(isa)) {
    std::fprintf(stderr, "rtgs-vp: error: RTGS_GOLDEN_ISA='%s': expected baseline, avx2, avx512 or auto\n", isa);
    return kExitUsage;
  }

  rtgs::Config cfg;
  try {
    rtgs::log::configure(g.log_spec);
    if (!g.log_file.empty()) rtgs::log::set_file(g.log_file);
    if (!g.config_file.empty()) rtgs::config_load_file(cfg, g.config_file);
    if (!g.hw.empty()) rtgs::config_apply_preset(cfg, "hw", g.hw);
    if (!g.algo.empty()) rtgs::config_apply_preset(cfg, "algo", g.algo);
    for (const auto& s : g.sets) rtgs::config_set_assignment(cfg, s);
    if (strict_protocol) cfg.sim.strict_protocol = true;
    rtgs::config_validate(cfg);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rtgs-vp: error: %s\n", e.what());
    return kExitUsage;
  }

  if (config_markdown) {
    std::cout << rtgs::config_reference_markdown();
    return 0;
  }
  if (g.dump_config) {
    std::cout << rtgs::config_dump_yaml(cfg);
    return 0;
  }

  rtgs::soc::Tracer::set_fifo_peaks(vcd_fifo_peaks);
  try {
    if (*smoke) {
      auto r = rtgs::soc::run_selftest(cfg, smoke_frames, vcd, trace_pattern);
      std::printf("rtgs-vp smoke: %u/%u frames completed the Input_done/gradient_ready/pruning_done protocol\n",
                  r.frames_ok, r.frames);
      std::printf("  simulated %.3f us, device busy %llu cycles at %.0f MHz, DRAM traffic %llu bytes, L2 hit rate %.1f %%\n",
                  r.sim_seconds * 1e6, (unsigned long long)r.device_cycles, cfg.clock.freq_mhz,
                  (unsigned long long)r.dram_bytes, 100.0 * r.l2_hit_rate);
      if (!r.vcd.empty()) std::printf("  waveform: %s\n", r.vcd.c_str());
      if (!r.error.empty()) {
        std::fprintf(stderr, "rtgs-vp smoke: FAILED: %s\n", r.error.c_str());
        return kExitRuntime;
      }
      std::printf("  platform ok\n");
      return 0;
    }
    if (*serve) {
      sopt.vcd = vcd;
      sopt.trace = trace_pattern;
      return rtgs::soc::run_serve(cfg, sopt);
    }
    if (*sweep) {
      sargs.quiet = g.quiet;
      return rtgs::soc::run_sweep(sargs);
    }
    if (*run) {
      if (seed_opt->count() > 0 && !rargs.dataset.empty()) {
        std::fprintf(stderr, "rtgs-vp run: error: --seed applies to the built-in scene, not to --dataset\n");
        return kExitUsage;
      }
      if (!run_size.empty()) {
        try {
          const auto wh = rtgs::cli::parse_size("--size", run_size);
          rargs.width = wh[0];
          rargs.height = wh[1];
        } catch (const rtgs::cli::ArgError& e) {
          std::fprintf(stderr, "rtgs-vp run: error: %s\n", e.what());
          return kExitUsage;
        }
      }
      if (!timeline_frames.empty()) {
        // A or A-B: digits only (sscanf's %lu would take a sign).
        const std::string& tf = timeline_frames;
        const size_t dash = tf.find('-');
        const std::string sa = tf.substr(0, dash), sb = dash == std::string::npos ? sa : tf.substr(dash + 1);
        const auto digits = [](const std::string& x) {
          return !x.empty() && x.size() <= 9 && x.find_first_not_of("0123456789") == std::string::npos;
        };
        const bool ok = digits(sa) && digits(sb);
        const unsigned long a = ok ? std::stoul(sa) : 0, b = ok ? std::stoul(sb) : 0;
        if (!ok || b < a) {
          std::fprintf(stderr, "rtgs-vp run: error: --timeline-frames: '%s' is not A-B or A (frame indices, A <= B)\n",
                       timeline_frames.c_str());
          return kExitUsage;
        }
        if (rargs.timeline.empty()) {
          std::fprintf(stderr, "rtgs-vp run: error: --timeline-frames needs --timeline FILE\n");
          return kExitUsage;
        }
        rargs.timeline_first = a;
        rargs.timeline_last = b;
      }
      rargs.quiet = g.quiet;
      rargs.vcd = vcd;
      rargs.trace = trace_pattern;
      return rtgs::soc::run_slam(rargs, cfg);
    }
    if (*render) return render_cmd(ra, cfg, vcd, trace_pattern);
    if (*gen) {
      std::array<int, 2> wh{};
      try {
        wh = rtgs::cli::parse_size("--size", gen_size);
      } catch (const rtgs::cli::ArgError& e) {
        std::fprintf(stderr, "rtgs-vp gen-scene: error: %s\n", e.what());
        return kExitUsage;
      }
      rtgs::dataset::SceneParams sp;
      sp.frames = gen_frames;
      sp.width = wh[0];
      sp.height = wh[1];
      sp.seed = gen_seed;
      try {
        rtgs::dataset::write_scene(gen_out, gen_format == "tum" ? rtgs::dataset::Format::tum : rtgs::dataset::Format::replica, sp);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "rtgs-vp gen-scene: error: %s\n", e.what());
        return kExitRuntime;
      }
      const auto K = rtgs::dataset::synthetic_intrinsics(sp.width, sp.height);
      std::printf("rtgs-vp gen-scene: wrote %d frames of %dx%d in %s layout to %s\n", sp.frames, sp.width, sp.height,
                  gen_format.c_str(), gen_out.c_str());
      std::printf("  intrinsics: --intrinsics %.6g,%.6g,%.6g,%.6g\n", K.fx, K.fy, K.cx, K.cy);
      return 0;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rtgs-vp: error: %s\n", e.what());
    return kExitRuntime;
  }
  std::cout << app.help();
  return 0;
}

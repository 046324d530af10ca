#include "rtgs/soc/slam_run.hpp"

#include <unistd.h>
#include "rtgs/soc/compare.hpp"

#include "rtgs/common/git_commit.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>

#include <sys/resource.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "rtgs/dataset/imgio.hpp"

#include "rtgs/common/host_profile.hpp"
#include "rtgs/common/log.hpp"
#include "rtgs/common/version.hpp"
#include "rtgs/dataset/dataset.hpp"
#include "rtgs/dataset/errors.hpp"
#include "rtgs/dataset/eval.hpp"
#include "rtgs/dataset/parse.hpp"
#include "rtgs/dataset/synthetic.hpp"
#include "rtgs/driver/rtgs_driver.h"
#include "rtgs/golden/ply.hpp"
#include "rtgs/slam/functional_backend.hpp"
#include "rtgs/slam/slam.hpp"
#include "rtgs/slam/platform_backend.hpp"
#include "rtgs/platform/sim_stats.hpp"
#include "rtgs/platform/timeline.hpp"
#include "rtgs/soc/html_report.hpp"
#include "rtgs/soc/soc.hpp"
#include "rtgs/soc/tracer.hpp"

namespace fs = std::filesystem;

namespace rtgs::soc {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_sigint(int) { g_stop.store(true); }

// The shared memory system over the whole run: L2 and DRAM counters (line counts are of the
// sampled sets when sim.memory_sample > 1; bytes are what the traffic stands for).
nlohmann::json memory_report(const Soc& soc, double sim_seconds, const Config& cfg) {
  const auto& l = soc.l2.stats();
  const auto& d = soc.dram.stats();
  const auto& rs = soc.router.stats();
  const uint64_t rows = d.row_hits + d.row_misses;
  nlohmann::json by = nlohmann::json::object();
  for (int id = 0; id <= platform::kInitCount; ++id) {  // (the last slot: no initiator, e.g. a flush)
    const auto& li = l.per_initiator[size_t(id)];
    const auto& di = d.per_initiator[size_t(id)];
    by[id < platform::kInitCount ? platform::initiator_name(id) : "other"] = {
        {"interconnect_bytes", rs.bytes[id]},
        {"interconnect_transactions", rs.transactions[id]},
        {"l2_requests", li.accesses},
        {"l2_hit_rate", li.hit_rate()},
        {"l2_bytes_read", li.bytes_read},
        {"l2_bytes_written", li.bytes_written},
        {"dram_bytes_read", di.bytes_read},
        {"dram_bytes_written", di.bytes_written},
        {"dram_activates", di.activates}};
  }
  uint64_t ic_bytes = 0;
  for (int id = 0; id <= platform::kInitCount; ++id) ic_bytes += rs.bytes[id];
  // The DRAM's own energy: the actions of all its traffic plus refresh and background.
  const auto e = timing::EnergyParams::from_config(cfg);
  const int channels = cfg.dram.bus_bits / 16;
  const uint64_t burst = uint64_t(cfg.dram.burst_bytes);
  const double rd = double((d.bytes_read + burst - 1) / burst), wr = double((d.bytes_written + burst - 1) / burst);
  const double dram_act_j = double(d.activates) * e.dram_act_pj * 1e-12;
  const double dram_rw_j = (rd * e.dram_read_burst_pj + wr * e.dram_write_burst_pj) * 1e-12;
  // Refresh runs whether or not there is traffic: every cell once per tREFI on every channel
  // (per-bank refresh spreads the same work over the bank pairs).
  const double dram_ref_j = double(channels) * sim_seconds / (cfg.dram.trefi_ns * 1e-9) * e.dram_refresh_pj * 1e-12;
  const double dram_bg_j = e.dram_background_mw * 1e-3 * channels * sim_seconds;
  // The L2's bandwidth utilisation: its ports' occupancy over their capacity.
  const double l2_cap = sim_seconds * double(std::max<unsigned>(1, soc.l2.ports()));
  return {{"by_initiator", by},
          {"l2",
           {{"hit_rate", l.total.hit_rate()},
            {"line_hits", l.total.line_hits},
            {"line_misses", l.total.line_misses},
            {"requests", l.total.accesses},
            {"sample", l.sample},
            {"fill_bytes", l.fill_bytes},
            {"writeback_bytes", l.writeback_bytes},
            {"atomic_ops", l.atomic_ops},
            {"atomic_conflicts", l.atomic_conflicts},
            {"bytes_read", l.total.bytes_read},
            {"bytes_written", l.total.bytes_written},
            {"port_wait_ns", l.port_wait.to_seconds() * 1e9},
            {"port_busy_ns", l.port_busy.to_seconds() * 1e9},
            {"utilization", l2_cap > 0 ? l.port_busy.to_seconds() / l2_cap : 0.0}}},
          {"interconnect", {{"bytes", ic_bytes}, {"unmapped", rs.unmapped}}},
          {"dram",
           {{"model", soc.dram.model_name()},
            {"bytes_read", d.bytes_read},
            {"bytes_written", d.bytes_written},
            {"row_hit_rate", rows ? double(d.row_hits) / double(rows) : 0.0},
            {"activates", d.activates},
            {"refresh", cfg.dram.refresh},
            {"scheduler", cfg.dram.scheduler},
            {"refreshes_met", d.refreshes},
            {"refresh_waits", d.refresh_waits},
            {"requests", d.requests},
            {"reordered", d.reordered},
            {"turnarounds", d.turnarounds},
            {"busy_s", d.busy.to_seconds()},
            {"bus_utilization", sim_seconds > 0 ? d.busy.to_seconds() / sim_seconds : 0.0},
            {"peak_gbps", soc.dram.peak_gbps()},
            {"energy",
             {{"activate_j", dram_act_j},
              {"read_write_j", dram_rw_j},
              {"refresh_j", dram_ref_j},
              {"background_j", dram_bg_j},
              {"total_j", dram_act_j + dram_rw_j + dram_ref_j + dram_bg_j}}}}}};
}

cv::Mat to_bgr8(const golden::Image<float>& img) {
  cv::Mat m(img.h, img.w, CV_8UC3);
  for (int y = 0; y < img.h; ++y)
    for (int x = 0; x < img.w; ++x)
      for (int c = 0; c < 3; ++c)
        m.at<cv::Vec3b>(y, x)[2 - c] = uint8_t(std::lround(std::clamp(img.at(c, y, x), 0.f, 1.f) * 255.f));
  return m;
}

std::string default_out_dir() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "run-%Y%m%d-%H%M%S", std::localtime(&t));
  fs::path p = fs::path("runs") / buf;
  for (int k = 2; fs::exists(p); ++k) p = fs::path("runs") / fmt::format("{}-{}", buf, k);
  return p.string();
}

}  // namespace

namespace {
// A folder that exists and takes files ("" = the current one): a probe folder made and removed
// in it (permission bits say nothing to root, nor of /proc).
bool writable_dir(const fs::path& d) {
  std::string probe = ((d.empty() ? fs::path(".") : d) / ".rtgs-vp-probe-XXXXXX").string();
  if (!::mkdtemp(probe.data())) return false;
  ::rmdir(probe.c_str());
  return true;
}
// A folder that exists and is writable, or whose nearest existing ancestor is.
bool creatable_dir(const fs::path& d) {
  fs::path p = fs::absolute(d);
  std::error_code ec;
  while (!p.empty() && !fs::exists(p, ec)) {
    if (p == p.parent_path()) break;
    p = p.parent_path();
  }
  return fs::is_directory(p, ec) && writable_dir(p);
}
}  // namespace

// What the frame's simulated time went to, along its critical path (docs/report.md, "Time
// breakdown"): the accelerator's RE phase split by the REs' busy / stall shares, the PEs' tail
// after the last RE, the Pose Unit's after the PEs, the SM kernels, and the host, driver and
// protocol in between (the rest). The parts sum to simulated_ns.
nlohmann::json time_breakdown(const nlohmann::json& f, double cycle_ns) {
  const nlohmann::json& u = f.at("units");
  const double accel = double(f.value("accel_cycles", uint64_t(0)));
  const double re = std::min(accel, double(u.value("re_cycles", uint64_t(0))));
  const double pe_tail = std::clamp(double(u.value("pe_cycles", uint64_t(0))) - re, 0.0, accel - re);
  const double pose = accel - re - pe_tail;
  double busy = 0, mem = 0, in = 0, out = 0;
  for (const auto& [name, act] : f.at("activity").items())
    if (name.rfind("re", 0) == 0 && name.size() > 2 && std::isdigit(static_cast<unsigned char>(name[2]))) {
      busy += act.value("busy_cycles", 0.0);
      mem += act.value("stall_memory_cycles", 0.0);
      in += act.value("stall_input_cycles", 0.0);
      out += act.value("stall_output_cycles", 0.0);
    }
  if (busy + mem + in + out == 0) busy = 1;  // no RE activity recorded: the phase counts as compute
  const double worked = busy + mem + in + out;
  const auto share = [&](double x) { return re * x / worked; };
  const double sim = f.value("simulated_ns", 0.0);
  const double sm = std::min(double(f.value("sm_ns", uint64_t(0))), std::max(0.0, sim - accel * cycle_ns));
  nlohmann::json b = {{"re_compute", share(busy) * cycle_ns},          {"re_memory_stall", share(mem) * cycle_ns},
                      {"re_subtile_wait", share(in) * cycle_ns},       {"re_merge_backpressure", share(out) * cycle_ns},
                      {"pe", pe_tail * cycle_ns},                      {"pose", pose * cycle_ns},
                      {"sm_kernels", sm},                              {"host_driver", std::max(0.0, sim - accel * cycle_ns - sm)}};
  return b;
}

int run_slam(const RunArgs& a, const Config& cfg) {
  // ---- inputs -------------------------------------------------------------------------
  std::unique_ptr<dataset::Sequence> seq;
  try {
    if (a.dataset.empty()) {
      dataset::SceneParams sp;
      sp.frames = a.frames > 0 ? a.frames : 30;
      sp.width = a.width > 0 ? a.width : 160;
      sp.height = a.height > 0 ? a.height : 120;
      sp.seed = a.seed;
      seq = std::make_unique<dataset::Sequence>(dataset::make_synthetic_sequence(sp));
    } else {
      dataset::DatasetOptions o;
      if (!a.format.empty() && a.format != "auto") o.format = dataset::parse_format(a.format);
      if (!a.intrinsics.empty()) o.intrinsics = dataset::parse_intrinsics(a.intrinsics);
      if (!a.depth_scale.empty()) o.depth_scale = dataset::parse_depth_scale(a.depth_scale);
      o.max_frames = a.frames > 0 ? size_t(a.frames) : 0;
      o.stride = size_t(std::max(1, a.stride));
      seq = std::make_unique<dataset::Sequence>(dataset::open_dataset(a.dataset, o));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rtgs-vp run: error: %s\n", e.what());
    return 2;
  }
  golden::GaussianMap<float> init_map;
  if (!a.init_map.empty()) {
    try {
      init_map = golden::read_ply(a.init_map);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rtgs-vp run: error: --init-map: %s\n", e.what());
      return 2;
    }
    if (init_map.size() == 0 || init_map.sh_degree != cfg.gs.sh_degree || init_map.isotropic != cfg.gs.isotropic) {
      std::fprintf(stderr,
                   "rtgs-vp run: error: --init-map '%s': %zu Gaussians, SH degree %d, %s; the configuration "
                   "wants SH degree %d, %s and at least one Gaussian\n",
                   a.init_map.c_str(), init_map.size(), init_map.sh_degree,
                   init_map.isotropic ? "isotropic" : "anisotropic", cfg.gs.sh_degree,
                   cfg.gs.isotropic ? "isotropic" : "anisotropic");
      return 2;
    }
  }
  // --compare: the other runs' reports, read and checked before the run.
  std::vector<CompareRef> compare_refs;
  for (const std::string& d : a.compare) {
    if (a.engine != "platform") {
      std::fprintf(stderr, "rtgs-vp run: error: --compare compares modelled time: it needs --engine platform\n");
      return 2;
    }
    try {
      compare_refs.push_back(load_compare(d, seq->name(), seq->intrinsics().width, seq->intrinsics().height));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rtgs-vp run: error: %s\n", e.what());
      return 2;
    }
  }
  // --timeline: the units' activity in simulated time (checked writable before the run).
  std::unique_ptr<platform::Timeline> timeline;
  struct TimelineGuard {
    ~TimelineGuard() { platform::set_timeline(nullptr); }
  } timeline_guard;
  if (!a.timeline.empty()) {
    if (a.engine != "platform") {
      std::fprintf(stderr, "rtgs-vp run: error: --timeline records the modelled units: it needs --engine platform\n");
      return 2;
    }
    try {
      timeline = std::make_unique<platform::Timeline>(a.timeline);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rtgs-vp run: error: --timeline: %s\n", e.what());
      return 2;
    }
    timeline->set_recording(a.timeline_first == 0);
    timeline->set_detail(uint32_t(cfg.sim.timeline_batch), cfg.sim.timeline_counter_ns);
    platform::set_timeline(timeline.get());
  }
  std::unique_ptr<platform::MmioTrace> mmio_trace;  // --trace-mmio: opened before anything is written
  if (!a.trace_mmio.empty()) {
    if (a.engine != "platform") {
      std::fprintf(stderr, "rtgs-vp run: error: --trace-mmio traces the device's registers: it needs --engine platform\n");
      return 2;
    }
    if (a.dry_run) {  // its folder must take the file; nothing opened
      if (!writable_dir(fs::path(a.trace_mmio).parent_path())) {
        std::fprintf(stderr, "rtgs-vp run: error: --trace-mmio: cannot write the mmio trace %s: its folder is missing "
                     "or not writable\n", a.trace_mmio.c_str());
        return 2;
      }
    } else {
      try {
        mmio_trace = std::make_unique<platform::MmioTrace>(a.trace_mmio);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "rtgs-vp run: error: --trace-mmio: %s\n", e.what());
        return 2;
      }
    }
  }
  std::shared_ptr<const firmware::FirmwarePlugin> fw_plugin;
  if (!a.firmware.empty()) {
    const char* why = a.engine != "platform" ? "runs on the SM stand-in: it needs --engine platform"
                      : !cfg.tech.offload    ? "with tech.offload=false (--hw edge-gpu) the SMs run everything as "
                                               "the GPU baseline, and no RTGS frame runs a plug-in"
                                             : nullptr;
    if (why) {
      std::fprintf(stderr, "rtgs-vp run: error: --firmware %s\n", why);
      return 2;
    }
    try {
      fw_plugin = firmware::FirmwarePlugin::load(a.firmware);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rtgs-vp run: error: %s\n", e.what());
      return 2;
    }
    if (cfg.algo.adaptive_pruning && !fw_plugin->abi().prune) {
      std::fprintf(stderr, "rtgs-vp run: error: --firmware %s has no prune callback, and adaptive pruning is on: with a "
                   "plug-in the pruning is the plug-in's (its render mask in shared memory); give it a prune callback, "
                   "or run with --algo baseline or --set algo.adaptive_pruning=false\n", fw_plugin->describe().c_str());
      return 2;
    }
    if (!fw_plugin->abi().preprocess) {
      std::fprintf(stderr, "rtgs-vp run: error: --firmware %s has no preprocess callback: in `run` the frame loop is "
                   "the built-in one and Steps 1-2 are what a plug-in replaces (docs/firmware.md)\n",
                   fw_plugin->describe().c_str());
      return 2;
    }
  }
  if (a.fast_forward > 0 && a.engine != "platform") {
    std::fprintf(stderr, "rtgs-vp run: error: --fast-forward skips the units' simulation: it needs --engine platform\n");
    return 2;
  }
  const std::string out = a.out.empty() ? default_out_dir() : a.out;
  if (a.dry_run) {
    if (!creatable_dir(out)) {
      std::fprintf(stderr, "rtgs-vp run: error: cannot create output folder '%s': no writable folder on its path\n",
                   out.c_str());
      return 2;
    }
    std::printf("rtgs-vp run: dry run: %s (%zu frames, %dx%d), engine %s, output %s: inputs and arguments ok, "
                "nothing simulated or written\n", seq->name().c_str(), seq->size(), seq->intrinsics().width,
                seq->intrinsics().height, a.engine.c_str(), out.c_str());
    return 0;
  }
  std::error_code ec;
  fs::create_directories(fs::path(out) / "renders", ec);
  if (ec) {
    std::fprintf(stderr, "rtgs-vp run: error: cannot create output folder '%s': %s\n", out.c_str(),
                 ec.message().c_str());
    return 2;
  }
  if (!a.quiet)
    std::printf("rtgs-vp run: %s (%zu frames, %dx%d), engine %s, output %s\n", seq->name().c_str(), seq->size(),
                seq->intrinsics().width, seq->intrinsics().height, a.engine.c_str(), out.c_str());

  // ---- the run ------------------------------------------------------------------------
  g_stop.store(false);
  auto old_handler = std::signal(SIGINT, on_sigint);
  slam::SlamOptions so;
  so.threads = cfg.sim.threads;
  so.raster.tile = cfg.tile.size;
  so.raster.subtile = cfg.tile.subtile;
  so.stop = &g_stop;
  if (!a.init_map.empty()) so.initial_map = &init_map;
  HostProfile::global().reset();
  const auto t_start = std::chrono::steady_clock::now();
  const double mhz = cfg.clock.freq_mhz;
  std::vector<double> frame_wall;  // host seconds per frame (wall clock)
  double last_mark = 0;
  // report.html's heat map and Gantt chart: the first tracking iteration of frame 1, armed on
  // the engine when frame 0 is done (arm_snapshot is set once the engine exists).
  IterationSnapshot snapshot;
  snapshot.frame = std::max<size_t>(1, a.fast_forward);  // (a frame the units simulate)
  std::function<void()> arm_snapshot;
  std::function<void(bool)> simulate_units;  // --fast-forward (set once the engine exists)
  sc_core::sc_time frame_began;  // --timeline: when the frame in flight started
  uint32_t vcd_slam_frame = 0;   // --vcd: host.slam_frame, the sequence's frame in flight
  so.progress = [&](const slam::FrameProgress& p) {
    vcd_slam_frame = uint32_t(p.frame + 1);
    if (p.frame + 1 == snapshot.frame && arm_snapshot) arm_snapshot();
    if (p.frame + 1 == a.fast_forward && simulate_units) simulate_units(true);
    if (timeline) {
      // The sequence's frames as slices on the host (their ids are the dataset's frame indices;
      // the device's frame ids count RTGS_execute calls).
      const sc_core::sc_time now = sc_core::sc_time_stamp();
      if (timeline->recording())
        timeline->slice(timeline->track("host CPU", "SLAM frames", 1), p.record->keyframe ? "keyframe" : "frame",
                        frame_began, now, int64_t(p.frame));
      frame_began = now;
      timeline->set_recording(p.frame + 1 >= a.timeline_first && p.frame + 1 <= a.timeline_last);
    }
    const double now = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    frame_wall.push_back(now - last_mark);
    last_mark = now;
    if (a.quiet) return;
    const auto& r = *p.record;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    const double eta = p.frame > 0 ? el / double(p.frame + 1) * double(p.total - p.frame - 1) : 0.0;
    const double model_s = double(r.accel_cycles) / (mhz * 1e6) + double(r.sm_ns) * 1e-9;
    std::printf("frame %zu/%zu %s %3dx%-3d it %3d loss %.5f gaussians %zu%s | ETA %.0f s\n", p.frame + 1, p.total,
                r.keyframe ? "KF " : "   ", r.width, r.height, r.tracking_iterations + r.refine_iterations, r.loss,
                r.gaussians,
                p.frame < a.fast_forward ? " | fast-forwarded"
                : model_s > 0            ? fmt::format(" | modelled {:.2f} ms ({:.1f} FPS)", model_s * 1e3, 1.0 / model_s).c_str()
                                         : "",
                eta);
    std::fflush(stdout);
  };
  slam::SlamResult res;
  golden::GaussianMap<float> final_map;
  nlohmann::json units, memory, sim_cost, driver, protocol;
  std::string failure;
  bool bad_input = false;  // the failure is a problem with the dataset (exit 2, not 1)
  double sim_seconds = 0;
  try {
    if (a.engine == "functional") {
      golden::RasterSettings rs = so.raster;
      slam::FunctionalBackend be(cfg.sim.threads, rs);
      arm_snapshot = [&] { be.snapshot_next_tracking(&snapshot); };
      slam::Slam s(cfg, be, so);
      res = s.run(*seq);
      final_map = s.map();
    } else {
      Soc soc("soc", cfg);
      std::unique_ptr<Tracer> tracer;
      if (!a.vcd.empty()) {
        tracer = std::make_unique<Tracer>(soc, a.vcd, a.trace);
        tracer->add(vcd_slam_frame, "host.slam_frame");  // (rtgs.frame is the device's FRAME_ID: one per doorbell)
      }
      if (mmio_trace) soc.trace_mmio(std::move(mmio_trace));
      arm_snapshot = [&] { soc.accel.snapshot_next_tracking(&snapshot); };
      simulate_units = [&](bool on) { soc.accel.set_unit_simulation(on); };
      soc.accel.set_unit_simulation(a.fast_forward == 0);
      soc.host.app = [&](platform::HostCpu& h) {
        try {
          // VP instrumentation for the per-frame counters no register holds.
          auto probe = [&soc] {
            // The units' energy per level and activity per instance, then the rest.
            std::map<std::string, uint64_t> c = soc.accel.counters();
            c["dram_bytes"] = soc.dram.bytes_total();
            const auto& rs = soc.router.stats();
            c["host_bytes"] = rs.bytes[platform::kInitHost];
            c["sm_bytes"] = rs.bytes[platform::kInitSm];
            c["rtgs_bytes"] = rs.bytes[platform::kInitRtgs];
            for (const auto& [name, ks] : soc.sm.kernel_stats()) c["sm_ns_" + name] = uint64_t(ks.busy_ns + 0.5);
            c["sim_ps"] = sc_core::sc_time_stamp().value();
            return c;
          };
          slam::PlatformBackend be(cfg, h, soc.sm, probe);
          be.set_lookahead(soc.accel.lookahead());
          if (fw_plugin) be.set_firmware(fw_plugin);
          slam::Slam s(cfg, be, so);
          res = s.run(*seq);
          final_map = s.map();
        } catch (const std::exception& e) {
          failure = e.what();
        }
      };
      sc_core::sc_start();
      sim_seconds = sc_core::sc_time_stamp().to_seconds();
      {
        // The driver's interrupt accounting: a run that took none while frames ended had its
        // frames found by the watchdog (a lost interrupt line, e.g. fault.drop_interrupts).
        uint64_t irqs = 0, wakeups = 0;
        rtgs_irq_stats(&irqs, &wakeups);
        const uint64_t frames = soc.rtgs.frames_done();
        // The protocol checker's findings (docs/protocol.md).
        nlohmann::json list = nlohmann::json::array();
        for (const auto& f : soc.rtgs.findings())
          list.push_back({{"kind", f.kind}, {"frame", f.frame}, {"time_ns", f.time_ns}, {"message", f.message}});
        protocol = {{"findings", list}, {"counts", soc.rtgs.finding_counts()}};
        if (cfg.sim.strict_protocol && !soc.rtgs.findings().empty() && failure.empty())
          failure = fmt::format("protocol checker (--strict-protocol): {} finding(s); the first, in device frame {}: {}: {}",
                                soc.rtgs.findings().size(), soc.rtgs.findings().front().frame,
                                soc.rtgs.findings().front().kind, soc.rtgs.findings().front().message);
        driver = {{"device_frames", frames}, {"interrupts", irqs}, {"watchdog_wakeups", wakeups}};
        if (frames > 0 && irqs == 0 && wakeups > 0)
          rtgs::log::get("driver")->warn("the driver took no interrupt in {} device frames: its watchdog found every "
                                   "frame's end ({} wake-ups). Is the interrupt line lost (fault.drop_interrupts)?",
                                   frames, wakeups);
      }
      if (timeline) {
        timeline->flush_levels(/*forget=*/true);  // the samplers live in the units, which end with soc
        // DRAM bandwidth per microsecond (bytes per us / 1e3 = GB/s); a gap falls back to 0.
        const uint32_t track = timeline->track("memory system", "DRAM", 0);
        const auto& bins = soc.dram.timeline_bytes_per_us();
        for (auto it = bins.begin(); it != bins.end(); ++it) {
          const auto us = [](uint64_t b) { return sc_core::sc_time(double(b), sc_core::SC_US); };
          timeline->counter(track, "DRAM bandwidth (GB/s)", us(it->first), double(it->second) / 1e3);
          const auto next = std::next(it);
          if (next == bins.end() || next->first != it->first + 1)
            timeline->counter(track, "DRAM bandwidth (GB/s)", us(it->first + 1), 0.0);
        }
      }
      units = soc.accel.report();
      memory = memory_report(soc, sim_seconds, cfg);
      // What the simulation itself cost: SystemC delta cycles, our threads' suspensions
      // (coroutine switches) and transactions, in total and per accelerator iteration.
      const auto& sc = platform::sim_counters();
      const size_t simulated = soc.accel.history().size() - size_t(soc.accel.iterations_fast_forwarded());
      const double its = double(std::max<size_t>(1, simulated));
      sim_cost = {{"accelerator_iterations", simulated},
                  {"fast_forwarded_iterations", soc.accel.iterations_fast_forwarded()},
                  {"delta_cycles", uint64_t(sc_core::sc_delta_count())},
                  {"thread_waits", sc.waits},
                  {"transactions", sc.transactions},
                  {"per_iteration",
                   {{"delta_cycles", double(sc_core::sc_delta_count()) / its},
                    {"thread_waits", double(sc.waits) / its},
                    {"transactions", double(sc.transactions) / its}}}};
      if (const golden::Lookahead* la = soc.accel.lookahead()) {
        const auto st = la->stats();  // Steps 1-3 computed ahead (sim.lookahead; docs/platform.md)
        sim_cost["lookahead"] = {{"started", st.started},
                                 {"projection_hits", st.projection_hits},
                                 {"forward_hits", st.forward_hits},
                                 {"misses", st.misses},
                                 {"wait_s", st.wait_s}};
      }
    }
  } catch (const std::exception& e) {
    failure = e.what();
  }
  std::signal(SIGINT, old_handler);
  if (failure.empty() && !res.error.empty()) {  // a frame failed: the report covers the frames before it
    failure = res.error;
    bad_input = res.bad_input;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  // ---- outputs ------------------------------------------------------------------------
  uint64_t kf = 0, total_cycles = 0, total_sm_ns = 0, track_cycles_nonkf = 0, track_sm_ns_nonkf = 0;
  double energy = 0, sm_energy = 0;
  size_t nonkf = 0, modelled_frames = 0;
  const size_t ff = std::min(a.fast_forward, res.frames.size());
  for (size_t k = 0; k < res.frames.size(); ++k) {
    const auto& f = res.frames[k];
    kf += f.keyframe;
    if (k < ff) continue;  // fast-forwarded: no modelled figures
    ++modelled_frames;
    total_cycles += f.accel_cycles;
    total_sm_ns += f.sm_ns;
    energy += f.energy_j;
    sm_energy += f.sm_energy_j;
    if (!f.keyframe) {
      ++nonkf;
      track_cycles_nonkf += f.accel_cycles;
      track_sm_ns_nonkf += f.sm_ns;
    }
  }
  const double model_total_s = double(total_cycles) / (mhz * 1e6) + double(total_sm_ns) * 1e-9;
  nlohmann::json rep;
  rep["rtgs_vp_version"] = RTGS_VP_VERSION;
  rep["rtgs_vp_commit"] = RTGS_VP_GIT_COMMIT;
  rep["engine"] = a.engine;
  rep["sequence"] = {{"name", seq->name()},
                     {"format", dataset::format_name(seq->format())},
                     {"frames_available", seq->size()},
                     {"width", seq->intrinsics().width},
                     {"height", seq->intrinsics().height}};
  auto& sum = rep["summary"];
  sum["frames"] = res.frames.size();
  sum["keyframes"] = kf;
  sum["stopped_early"] = res.stopped || g_stop.load();
  sum["ate_rmse_m"] = res.has_ate ? nlohmann::json(res.ate_all.rmse) : nlohmann::json(nullptr);
  sum["ate_rmse_keyframes_m"] = res.has_ate ? nlohmann::json(res.ate_keyframes.rmse) : nlohmann::json(nullptr);
  const bool has_psnr = !res.eval.empty() && std::isfinite(res.psnr_mean);  // none when the run failed early
  sum["psnr_db"] = has_psnr ? nlohmann::json(res.psnr_mean) : nlohmann::json(nullptr);
  sum["ssim"] = has_psnr ? nlohmann::json(res.ssim_mean) : nlohmann::json(nullptr);
  {
    // Depth complexity over every tracking iteration at its rendered resolution.
    slam::RenderWork w;
    for (const auto& f : res.frames) {
      w.visited += f.work.visited;
      w.blended += f.work.blended;
      w.pixels += f.work.pixels;
      w.terminated += f.work.terminated;
    }
    const auto per = [&](uint64_t x) {
      return w.pixels ? nlohmann::json(double(x) / double(w.pixels)) : nlohmann::json(nullptr);
    };
    sum["fragments_visited_per_pixel"] = per(w.visited);
    sum["fragments_blended_per_pixel"] = per(w.blended);
    sum["early_termination_fraction"] = per(w.terminated);
  }
  sum["gaussians_final"] = res.gaussians;
  sum["gaussians_pruned"] = res.total_pruned;
  // Modelled figures (platform engine): a frame lasts its accelerator cycles plus the SM
  // stand-in's kernel time (the protocol serialises them per iteration).
  const double track_s = double(track_cycles_nonkf) / (mhz * 1e6) + double(track_sm_ns_nonkf) * 1e-9;
  sum["modelled_fps_tracking"] = track_s > 0 ? nlohmann::json(double(nonkf) / track_s) : nlohmann::json(nullptr);
  sum["modelled_fps_overall"] = model_total_s > 0 ? nlohmann::json(double(modelled_frames) / model_total_s)
                                                  : nlohmann::json(nullptr);
  sum["modelled_energy_per_frame_j"] = modelled_frames == 0 ? 0.0 : energy / double(modelled_frames);
  // The plug-in's power while it works (its datapaths, buffers, cache and leakage: what the
  // paper's 8.11 W from PrimePower covers) and the system's over the modelled time (with its
  // L2 and DRAM share and the SM kernels).
  sum["modelled_power_w"] = units.is_null() || !units["energy"].contains("plugin_power_w")
                                ? nlohmann::json(nullptr)
                                : units["energy"]["plugin_power_w"];
  sum["modelled_system_power_w"] = model_total_s > 0 ? nlohmann::json(energy / model_total_s) : nlohmann::json(nullptr);
  sum["area_mm2"] = units.is_null() ? nlohmann::json(nullptr) : units["area"]["total_mm2"];
  sum["paper_area_mm2"] = 28.41;
  sum["modelled_sm_energy_per_frame_j"] = modelled_frames == 0 ? 0.0 : sm_energy / double(modelled_frames);
  sum["fast_forwarded_frames"] = ff;
  {
    const auto& t = cfg.tech;
    const int on = int(t.gmu) + int(t.rb_reuse) + int(t.wsu_pairing) + int(t.subtile_streaming) + int(t.re_pe_pipelining);
    sum["hw"] = !t.offload ? "edge-gpu" : on == 5 ? "rtgs" : on == 0 ? "baseline" : "custom";
  }
  sum["paper_power_w"] = 8.11;
  sum["simulated_seconds"] = sim_seconds;
  sum["sim_wall_s"] = wall;
  if (!failure.empty()) sum["error"] = failure;
  nlohmann::json frames = nlohmann::json::array();
  const double cycle_ps = 1e6 / mhz;
  for (size_t k = 0; k < res.frames.size(); ++k) {
    const auto& f = res.frames[k];
    // The probe's counters: energy (pJ) per level and unit, activity (ps) per unit instance
    // and state, the frame's simulated time; the rest are the units' per-frame counters.
    nlohmann::json energy_j = nlohmann::json::object(), activity = nlohmann::json::object(), counters = nlohmann::json::object();
    double sim_ns = 0;
    for (const auto& [key, v] : f.counters) {
      if (key.rfind("energy_pj.", 0) == 0) {
        const std::string rest = key.substr(10);
        const size_t dot = rest.find('.');
        if (dot == std::string::npos) energy_j[rest + "_j"] = double(v) * 1e-12;
        else energy_j[rest.substr(0, dot)][rest.substr(dot + 1) + "_j"] = double(v) * 1e-12;
      } else if (key.rfind("act.", 0) == 0) {
        const std::string rest = key.substr(4);
        const size_t dot = rest.find('.');
        activity[rest.substr(0, dot)][rest.substr(dot + 1) + "_cycles"] = double(v) / cycle_ps;
      } else if (key == "sim_ps") {
        sim_ns = double(v) * 1e-3;
      } else {
        counters[key] = v;
      }
    }
    if (!energy_j.empty()) {
      double plugin = 0;
      for (const char* g : {"datapath", "sram", "static"})
        if (energy_j.contains(g))
          for (const auto& [k2, v2] : energy_j[g].items()) plugin += v2.get<double>();
      plugin += energy_j.value("gsc_j", 0.0);
      energy_j["plugin_j"] = plugin;
      energy_j["total_j"] = plugin + energy_j.value("l2_j", 0.0) + energy_j.value("dram_j", 0.0);
    }
    frames.push_back({{"index", f.index},
                      {"timestamp", f.timestamp},
                      {"keyframe", f.keyframe},
                      {"fast_forwarded", k < ff},
                      {"width", f.width},
                      {"height", f.height},
                      {"tracking_iterations", f.tracking_iterations},
                      {"refine_iterations", f.refine_iterations},
                      {"mapping_iterations", f.mapping_iterations},
                      {"loss", f.loss},
                      {"gaussians", f.gaussians},
                      {"pruned", f.pruned},
                      {"intersections", f.intersections},
                      {"fragments_visited", f.work.visited},
                      {"fragments_blended", f.work.blended},
                      {"fragments_bp", f.fragments_bp >= 0 ? nlohmann::json(f.fragments_bp) : nlohmann::json(nullptr)},
                      {"pixels_rendered", f.work.pixels},
                      {"pixels_terminated", f.work.terminated},
                      {"accel_cycles", f.accel_cycles},
                      {"sm_ns", f.sm_ns},
                      {"energy_j", f.energy_j},
                      {"sm_energy_j", f.sm_energy_j},
                      {"simulated_ns", sim_ns},
                      {"energy", energy_j},
                      {"activity", activity},
                      {"units", counters}});
    frames.back()["time_breakdown_ns"] = time_breakdown(frames.back(), 1e3 / cfg.clock.freq_mhz);
  }
  rep["frames"] = frames;
  {
    // The run's breakdown: tracking frames, keyframes and all frames (seconds of simulated time).
    nlohmann::json tb = nlohmann::json::object();
    for (const auto& f : frames) {
      if (f.value("fast_forwarded", false)) continue;
      for (const char* g : {"all", f.value("keyframe", false) ? "keyframes" : "tracking"}) {
        nlohmann::json& t = tb[g];
        for (const auto& [k, v] : f["time_breakdown_ns"].items())
          t[k] = (t.contains(k) ? t[k].get<double>() : 0.0) + v.get<double>() * 1e-9;
      }
    }
    rep["summary"]["time_breakdown_s"] = tb;
  }
  if (!units.is_null()) rep["units"] = units;
  if (!memory.is_null()) rep["memory"] = memory;
  if (!driver.is_null()) rep["driver"] = driver;
  if (!protocol.is_null()) rep["protocol"] = protocol;
  rep["firmware"] = a.firmware.empty() ? std::string("built-in") : a.firmware;
  {
    // Host-side cost of the simulation (wall clock and memory: the only fields that change
    // between identical runs, with summary.sim_wall_s).
    uint64_t track_its = 0;
    for (const auto& f : res.frames) track_its += uint64_t(f.tracking_iterations + f.refine_iterations);
    nlohmann::json h;
    h["wall_s"] = wall;
    h["s_per_frame"] = res.frames.empty() ? nlohmann::json(nullptr) : nlohmann::json(wall / double(res.frames.size()));
    h["tracking_iterations"] = track_its;
    h["frame_wall_s"] = frame_wall;
    h["simulated_cycles_per_host_s"] = wall > 0 ? double(total_cycles) / wall : 0.0;
    if (!sim_cost.is_null()) h["systemc"] = sim_cost;
    double accounted = 0;
    nlohmann::json prof = nlohmann::json::object();
    for (const auto& e : HostProfile::global().snapshot()) {
      if (e.calls == 0) continue;
      prof[e.name] = {{"s", e.seconds}, {"calls", e.calls}};
      if (e.concurrent) prof[e.name]["concurrent"] = true;  // overlaps the others (background job)
      else accounted += e.seconds;
    }
    h["profile"] = prof;
    h["unaccounted_s"] = std::max(0.0, wall - accounted);
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    h["peak_rss_mib"] = double(ru.ru_maxrss) / 1024.0;  // Linux: KiB
    rep["host"] = h;
  }
  rep["config"] = config_to_json(cfg);
  if (!compare_refs.empty()) rep["summary"]["comparisons"] = compare_runs(rep, compare_refs);
  {
    std::ofstream os(fs::path(out) / "report.json");
    os << rep.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";  // a path in Latin-1 stays readable
  }
  try {
    dataset::write_tum_trajectory(fs::path(out) / "trajectory.txt", res.trajectory);
    if (final_map.size() > 0) golden::write_ply((fs::path(out) / "map.ply").string(), final_map);
    const auto t_page = std::chrono::steady_clock::now();  // the page's cost (docs/report.md)
    HtmlReportInputs hin;
    hin.report = &rep;
    hin.snapshot = &snapshot;
    // Evaluated renders: every one as a PNG file, up to 12 (evenly spread) in report.html.
    const size_t n_eval = res.eval.size(), page_renders = std::min<size_t>(12, n_eval);
    for (size_t i = 0; i < n_eval; ++i) {
      const auto& ev = res.eval[i];
      if (ev.render.empty()) continue;
      const auto fr = seq->load(ev.frame);
      cv::Mat side;
      cv::hconcat(to_bgr8(ev.render), to_bgr8(fr.rgb), side);
      imgio::imwrite((fs::path(out) / "renders" / fmt::format("frame{:06d}.png", ev.frame)).string(), side);
      if (page_renders > 0 && (i * page_renders) % n_eval < page_renders) {
        HtmlReportInputs::Render r{ev.frame, ev.psnr, ev.ssim, {}};
        imgio::imencode(".png", side, r.png);
        hin.renders.push_back(std::move(r));
      }
    }
    // Trajectory: camera centres, the estimate aligned onto the ground truth when there is one.
    {
      std::vector<dataset::Mat4d> est;
      for (const auto& p : res.trajectory) est.push_back(p.T_cw);
      const auto ce = dataset::camera_centres(est);
      const bool aligned = res.has_ate && res.ate_all.aligned.size() == ce.size();
      for (size_t k = 0; k < ce.size(); ++k) {
        const auto& c = aligned ? res.ate_all.aligned[k] : ce[k];
        hin.estimate.push_back({c.x(), c.y(), c.z()});
      }
      if (res.has_ate) {
        std::vector<dataset::Mat4d> gt;
        for (size_t k = 0; k < res.trajectory.size(); ++k) gt.push_back(*seq->frame_info(k).T_cw);
        for (const auto& c : dataset::camera_centres(gt)) hin.ground_truth.push_back({c.x(), c.y(), c.z()});
      }
    }
    write_html_report((fs::path(out) / "report.html").string(), hin);
    rtgs::log::get("run")->info("report.html written in {:.3f} s (renders and the page; the run took {:.1f} s)",
                                std::chrono::duration<double>(std::chrono::steady_clock::now() - t_page).count(), wall);
    if (timeline) timeline->write();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rtgs-vp run: error writing outputs: %s\n", e.what());
    return 1;
  }
  if (!a.quiet) {
    std::printf("\n%-28s %s\n", "frames / keyframes", fmt::format("{} / {}", res.frames.size(), kf).c_str());
    if (res.has_ate)
      std::printf("%-28s %.2f cm (keyframes %.2f cm)\n", "ATE RMSE", res.ate_all.rmse * 100, res.ate_keyframes.rmse * 100);
    if (has_psnr) std::printf("%-28s %.2f dB, SSIM %.3f\n", "PSNR", res.psnr_mean, res.ssim_mean);
    std::printf("%-28s %zu (%llu pruned)\n", "Gaussians", res.gaussians, (unsigned long long)res.total_pruned);
    if (ff > 0) std::printf("%-28s %zu (no modelled figures for them)\n", "fast-forwarded frames", ff);
    if (model_total_s > 0) {
      std::printf("%-28s %.1f FPS tracking, %.1f FPS overall\n", "modelled speed",
                  sum["modelled_fps_tracking"].is_null() ? 0.0 : sum["modelled_fps_tracking"].get<double>(),
                  sum["modelled_fps_overall"].get<double>());
      std::printf("%-28s %.3g J/frame, %.2f W (paper: 8.11 W)\n", "modelled energy / power",
                  sum["modelled_energy_per_frame_j"].get<double>(),
                  sum["modelled_power_w"].is_number() ? sum["modelled_power_w"].get<double>() : 0.0);
    }
    std::printf("%-28s %.1f s\n", "host time", wall);
    std::printf("%-28s %s\n", "outputs", out.c_str());
  }
  if (!failure.empty()) {
    std::fprintf(stderr, "rtgs-vp run: error: %s\n", failure.c_str());
    if (!res.error.empty())
      std::fprintf(stderr, "rtgs-vp run: stopped at frame %zu; report, trajectory and map of the %zu frame%s before it written to %s\n",
                   res.error_frame, res.frames.size(), res.frames.size() == 1 ? "" : "s", out.c_str());
    return bad_input ? 2 : 1;
  }
  if (g_stop.load()) {
    std::fprintf(stderr, "rtgs-vp run: interrupted; report and trajectory of %zu frames written to %s\n",
                 res.frames.size(), out.c_str());
    return 130;
  }
  return 0;
}

}  // namespace rtgs::soc

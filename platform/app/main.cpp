// rtgs-vp: the RTGS virtual platform binary. Subcommands: run (SLAM on a sequence),
// render (one image), gen-scene (write the built-in scene), smoke (platform self-check).
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <systemc>  // declares sc_main with C linkage
#include <fmt/format.h>

#include "rtgs/common/config.hpp"
#include "rtgs/common/log.hpp"
#include "rtgs/common/version.hpp"
#include "rtgs/platform/sim.hpp"
#include "rtgs/soc/selftest.hpp"

namespace {

// Exit codes: 0 success, 1 runtime failure, 2 bad usage / bad input, 3 not built yet.
constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;
constexpr int kExitNotBuilt = 3;

struct Global {
  std::string config_file;
  std::vector<std::string> sets;
  std::string hw, algo;
  std::string log_spec;
  std::string log_file;
  bool dump_config = false;
  bool quiet = false;
};

int not_built(const std::string& what, const std::string& issue) {
  std::fprintf(stderr,
               "rtgs-vp: '%s' is not built yet in this version (%s); nothing was run.\n",
               what.c_str(), issue.c_str());
  return kExitNotBuilt;
}

}  // namespace

// libsystemc provides main() and calls sc_main().
int sc_main(int argc, char** argv) {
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
  app.add_option("--hw", g.hw, "hardware preset: rtgs (all techniques on) or baseline (all off)")
      ->check(CLI::IsMember({"rtgs", "baseline"}));
  app.add_option("--algo", g.algo, "algorithm preset: rtgs (pruning + downsampling) or baseline")
      ->check(CLI::IsMember({"rtgs", "baseline"}));
  app.add_option("--log", g.log_spec, "log levels, e.g. info or re=debug,gmu=info (default: warn)");
  app.add_option("--log-file", g.log_file, "also write the log to this file");
  app.add_flag("--dump-config", g.dump_config, "print the effective configuration as YAML and exit");
  bool config_markdown = false;
  app.add_flag("--config-reference", config_markdown,
               "print the configuration reference (every key, default, range) as Markdown and exit");
  app.add_flag("-q,--quiet", g.quiet, "no progress output");

  auto* run = app.add_subcommand("run", "run 3DGS-SLAM on an RGB-D sequence (TUM/Replica/built-in scene)");
  run->allow_extras();
  auto* render = app.add_subcommand("render", "render one image of a PLY map at a pose");
  render->allow_extras();
  auto* gen = app.add_subcommand("gen-scene", "write the built-in synthetic RGB-D scene to disk");
  gen->allow_extras();
  auto* smoke = app.add_subcommand(
      "smoke", "platform self-check: host driver, SM firmware and RTGS controller run the frame protocol "
               "over the router, L2 and DRAM (buffers are moved, nothing is rendered)");
  unsigned smoke_frames = 8;
  smoke->add_option("--frames", smoke_frames, "frames to run (default 8; every 4th is a keyframe)")
      ->check(CLI::Range(1, 100000));
  std::string vcd, trace_pattern;
  app.add_option("--vcd", vcd, "write a VCD waveform of the run to this file");
  app.add_option("--trace", trace_pattern, "comma list of globs selecting VCD signals (default: all)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitUsage;
  }

  rtgs::Config cfg;
  try {
    rtgs::log::configure(g.log_spec);
    if (!g.log_file.empty()) rtgs::log::set_file(g.log_file);
    if (!g.config_file.empty()) rtgs::config_load_file(cfg, g.config_file);
    if (!g.hw.empty()) rtgs::config_apply_preset(cfg, "hw", g.hw);
    if (!g.algo.empty()) rtgs::config_apply_preset(cfg, "algo", g.algo);
    for (const auto& s : g.sets) rtgs::config_set_assignment(cfg, s);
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
    if (*run) return not_built("run", "the SLAM run lands with the SLAM issue");
    if (*render) return not_built("render", "rendering lands with the golden-model issue");
    if (*gen) return not_built("gen-scene", "the built-in scene lands with the SLAM issue");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rtgs-vp: error: %s\n", e.what());
    return kExitRuntime;
  }
  std::cout << app.help();
  return 0;
}

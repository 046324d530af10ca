#include "rtgs/soc/sm_program.hpp"

#include <dlfcn.h>

#include <cmath>

#include <fmt/format.h>

#include "rtgs/common/log.hpp"
#include "rtgs/firmware/formats.hpp"
#include "rtgs/firmware/kernels.hpp"
#include "rtgs/firmware/protocol.hpp"
#include "rtgs/platform/flags.hpp"
#include "rtgs/rtgs_regs.h"

namespace rtgs::soc {

std::shared_ptr<FirmwarePlugin> FirmwarePlugin::load(const std::string& path) {
  std::shared_ptr<FirmwarePlugin> p(new FirmwarePlugin());
  p->path_ = path;
  // A path without a slash would make dlopen search the library path: take it as a file.
  const std::string file = path.find('/') == std::string::npos ? "./" + path : path;
  p->handle_ = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!p->handle_) {
    const char* e = ::dlerror();
    throw std::invalid_argument(fmt::format("--firmware {}: cannot load it: {}", path, e ? e : "unknown error"));
  }
  auto fn = reinterpret_cast<rtgs_firmware_plugin_fn>(::dlsym(p->handle_, RTGS_FIRMWARE_PLUGIN_SYMBOL));
  if (!fn)
    throw std::invalid_argument(fmt::format("--firmware {}: not a firmware plug-in (it exports no {}(); see "
                                            "rtgs/firmware/rtgs_firmware.h)", path, RTGS_FIRMWARE_PLUGIN_SYMBOL));
  p->abi_ = fn();
  if (!p->abi_) throw std::invalid_argument(fmt::format("--firmware {}: {}() returned NULL", path, RTGS_FIRMWARE_PLUGIN_SYMBOL));
  if (p->abi_->abi_version != RTGS_FW_ABI_VERSION)
    throw std::invalid_argument(fmt::format("--firmware {}: built for firmware ABI version {}; this rtgs-vp speaks version {}",
                                            path, p->abi_->abi_version, RTGS_FW_ABI_VERSION));
  if (!p->abi_->name || !*p->abi_->name)
    throw std::invalid_argument(fmt::format("--firmware {}: the plug-in has no name", path));
  p->name_ = p->abi_->name;
  return p;
}

FirmwarePlugin::~FirmwarePlugin() {
  if (handle_) ::dlclose(handle_);
}

std::string FirmwarePlugin::describe() const { return fmt::format("firmware plug-in '{}' ({})", name_, path_); }

std::string check_sm_frame(const Soc& soc, const rtgs_sm_frame& f) {
  if (f.width == 0 || f.height == 0 || f.width > 8192 || f.height > 8192)
    return fmt::format("image size {}x{} outside [1, 8192]", f.width, f.height);
  if (!(f.fx > 0) || !(f.fy > 0)) return fmt::format("focal lengths {} / {} must be positive", f.fx, f.fy);
  if (f.seq == 0) return "sequence number 0 (sequences start at 1: rtgs_next_seq())";
  if (f.block_bytes == 0) return "sorted-Gaussian block of 0 bytes";
  if (!soc.in_dram(f.store_addr, firmware::store_bytes(0, 0, false)))
    return fmt::format("Gaussian store at 0x{:x} outside DRAM", f.store_addr);
  if (!soc.in_dram(f.block_addr, f.block_bytes))
    return fmt::format("sorted-Gaussian block [0x{:x}, +{}) outside DRAM", f.block_addr, f.block_bytes);
  if (f.pose_addr && !soc.in_dram(f.pose_addr, sizeof(firmware::PoseBlock)))
    return fmt::format("pose block at 0x{:x} outside DRAM", f.pose_addr);
  return "";
}

namespace {

// One frame's SM side: the built-in Steps 1-2 and, for a plug-in, the rtgs_fw_sm it calls.
struct FrameProgram {
  platform::SmCluster* sm = nullptr;
  firmware::SmFrameParams p;
  rtgs_sm_frame f{};
  golden::Camera<float> cam;
  golden::RasterSettings rs;
  firmware::ProjectedBlock prev;
  std::shared_ptr<const FirmwarePlugin> plugin;
  int64_t input_done_written = -1;  // the last iteration whose Input_done the SM side wrote

  void builtin_preprocess() {
    auto c = cam;
    if (f.pose_addr) {  // tracking: the pose the Pose Unit last wrote
      firmware::PoseBlock pb;
      sm->bus.read(f.pose_addr, &pb, sizeof pb);
      c.set_T_cw(firmware::pose_matrix(pb));
    }
    firmware::kernel_preprocess(*sm, f.store_addr, c, rs, nullptr, /*resort=*/true, prev, f.block_addr);
    if (firmware::projected_bytes(prev) > f.block_bytes)
      throw std::runtime_error(fmt::format("sorted-Gaussian block of {} bytes exceeds its {} bytes",
                                           firmware::projected_bytes(prev), f.block_bytes));
  }

  // rtgs_fw_sm's functions.
  static FrameProgram& self(void* ctx) { return *static_cast<FrameProgram*>(ctx); }
  static int mem_read(void* ctx, uint64_t a, void* dst, size_t n) {
    return self(ctx).sm->bus.try_read(a, dst, n) == tlm::TLM_OK_RESPONSE ? 0 : -1;
  }
  static int mem_write(void* ctx, uint64_t a, const void* src, size_t n) {
    return self(ctx).sm->bus.try_write(a, src, n) == tlm::TLM_OK_RESPONSE ? 0 : -1;
  }
  static uint32_t reg_read(void* ctx, uint32_t off) {
    auto& s = self(ctx);
    return off < RTGS_REGS_SIZE ? s.sm->bus.read32(s.p.regs_base + (off & ~3u)) : 0u;
  }
  static void compute(void* ctx, const char* kernel, double ns) {
    if (ns > 0) self(ctx).sm->compute(kernel ? kernel : "plug-in", ns);
  }
  static void wait_ns(void* ctx, uint64_t ns) {
    auto& bus = self(ctx).sm->bus;
    bus.advance(sc_core::sc_time(double(ns), sc_core::SC_NS));
    bus.sync();
  }
  static uint64_t now_ns(void* ctx) { return uint64_t(self(ctx).sm->bus.now().to_seconds() * 1e9 + 0.5); }
  static int write_flag(void* ctx, uint32_t off, uint32_t it) {
    auto& s = self(ctx);
    if (off != RTGS_FLAG_INPUT_DONE && off != RTGS_FLAG_PRUNING_DONE) return -1;  // the SMs write only these
    platform::write_flag(s.sm->bus, s.p.flags_base, off, {s.p.seq, s.p.frame, it, 1});
    if (off == RTGS_FLAG_INPUT_DONE) s.input_done_written = it;
    return 0;
  }
  static int wait_flag(void* ctx, uint32_t off, uint32_t it) {
    auto& s = self(ctx);
    auto g = platform::poll_flag(s.sm->bus, s.p.flags_base, off, s.p.seq, s.p.frame, it, s.p.timeout, s.p.poll, s.p.poll_max);
    return g.result == platform::FlagWait::Ok ? RTGS_FW_FLAG_OK
           : g.result == platform::FlagWait::Timeout ? RTGS_FW_FLAG_TIMEOUT : RTGS_FW_FLAG_WRONG_FRAME;
  }
  static int preprocess_builtin(void* ctx, uint32_t) {
    auto& s = self(ctx);
    try {
      s.builtin_preprocess();
      return 0;
    } catch (const std::exception& e) {
      log::get("firmware")->error("{}: built-in preprocessing failed: {}", s.plugin ? s.plugin->describe() : "SMs", e.what());
      return -1;
    }
  }
  static void log_line(void* ctx, int level, const char* msg) {
    auto& s = self(ctx);
    auto lg = log::get("firmware");
    const std::string who = s.plugin ? s.plugin->name() : "firmware";
    switch (level) {
      case 0: lg->debug("{}: {}", who, msg ? msg : ""); break;
      case 1: lg->info("{}: {}", who, msg ? msg : ""); break;
      case 2: lg->warn("{}: {}", who, msg ? msg : ""); break;
      default: lg->error("{}: {}", who, msg ? msg : ""); break;
    }
  }
  rtgs_fw_sm api() {
    return rtgs_fw_sm{this, mem_read, mem_write, reg_read, compute, wait_ns, now_ns, write_flag, wait_flag, preprocess_builtin, log_line};
  }

  // After a plug-in's frame: when the device gave up waiting for a flag the SM side owes it,
  // say which plug-in did not write it.
  std::string blame(const std::string& sm_error) {
    auto& bus = sm->bus;
    const sc_core::sc_time deadline = bus.now() + p.timeout + p.timeout;
    bool ran = false;
    for (;;) {  // until the device ran this frame (its FRAME_SEQ) and left it
      const uint32_t seq = bus.read32(p.regs_base + RTGS_REG_FRAME_SEQ);
      const uint32_t st = bus.read32(p.regs_base + RTGS_REG_STATUS);
      const bool running = st == RTGS_STATE_EXECUTING || st == RTGS_STATE_WAIT_PRUNING;
      if (seq == p.seq && (st == RTGS_STATE_ERROR || (ran && !running))) break;
      ran = ran || (seq == p.seq && running);
      if (bus.now() >= deadline) return sm_error;
      bus.advance(p.poll_max > p.poll ? p.poll_max : p.poll);
      bus.sync();
    }
    if (bus.read32(p.regs_base + RTGS_REG_STATUS) != RTGS_STATE_ERROR ||
        bus.read32(p.regs_base + RTGS_REG_ERROR_CODE) != RTGS_ERRCODE_FLAG_TIMEOUT)
      return sm_error;
    const uint64_t addr = uint64_t(bus.read32(p.regs_base + RTGS_REG_ERROR_ADDR_LO)) |
                          (uint64_t(bus.read32(p.regs_base + RTGS_REG_ERROR_ADDR_HI)) << 32);
    const uint32_t off = uint32_t(addr - p.flags_base);
    if (off != RTGS_FLAG_INPUT_DONE && off != RTGS_FLAG_PRUNING_DONE) return sm_error;
    const uint32_t it = bus.read32(p.regs_base + RTGS_REG_CUR_ITER);
    std::string m = fmt::format("{} never wrote {} for frame {} iteration {}; the device timed out waiting for it "
                                "(sim.flag_timeout_us = {:g} us)",
                                plugin->describe(), platform::flag_name(off), p.frame, it, std::round(p.timeout.to_seconds() * 1e9) / 1e3);
    if (!sm_error.empty()) m += "; the plug-in: " + sm_error;
    return m;
  }
};

}  // namespace

void launch_sm_frame(Soc& soc, const rtgs_sm_frame& f, std::shared_ptr<std::string> error,
                     std::shared_ptr<const FirmwarePlugin> plugin) {
  auto prog = std::make_shared<FrameProgram>();
  prog->p = firmware::SmFrameParams::make(soc.cfg, f.seq, f.frame_id, f.keyframe != 0);
  prog->p.render_only = f.render_only != 0;
  prog->f = f;
  prog->plugin = std::move(plugin);
  auto& cam = prog->cam;
  cam.width = int(f.width);
  cam.height = int(f.height);
  cam.fx = f.fx; cam.fy = f.fy; cam.cx = f.cx; cam.cy = f.cy;
  golden::Mat4<float> T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = f.T_cw[r * 4 + c];
  cam.set_T_cw(T);
  prog->rs.tile = soc.cfg.tile.size;
  prog->rs.subtile = soc.cfg.tile.subtile;
  soc.sm.launch([prog, error](platform::SmCluster& sm) {
    prog->sm = &sm;
    const FirmwarePlugin* pl = prog->plugin.get();
    try {
      if (pl && pl->abi().run_frame) {  // the plug-in's own frame loop
        const rtgs_fw_sm api = prog->api();
        const int rc = pl->abi().run_frame(&api, &prog->f);
        *error = rc == 0 ? "" : fmt::format("{}: run_frame returned {}", pl->describe(), rc);
      } else {
        firmware::FrameKernels k;
        k.preprocess = [prog, pl](platform::SmCluster&, unsigned it) {
          if (!pl || !pl->abi().preprocess) return prog->builtin_preprocess();
          const rtgs_fw_sm api = prog->api();
          if (const int rc = pl->abi().preprocess(&api, &prog->f, it); rc != 0)
            throw std::runtime_error(fmt::format("{}: preprocess returned {} in iteration {}", pl->describe(), rc, it));
        };
        if (pl && pl->abi().prune)
          k.prune = [prog, pl](platform::SmCluster&, unsigned it) {
            const rtgs_fw_sm api = prog->api();
            if (const int rc = pl->abi().prune(&api, &prog->f, it); rc != 0)
              throw std::runtime_error(fmt::format("{}: prune returned {} in iteration {}", pl->describe(), rc, it));
          };
        *error = firmware::sm_run_frame(sm, prog->p, k).error;
      }
    } catch (const std::exception& e) {  // a kernel failed: the device will miss a flag
      *error = fmt::format("SM kernel failed: {}", e.what());
    }
    if (pl) *error = prog->blame(*error);
  });
}

}  // namespace rtgs::soc

#include "rtgs/firmware/plugin.hpp"

#include <dlfcn.h>

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "rtgs/common/log.hpp"
#include "rtgs/platform/flags.hpp"
#include "rtgs/rtgs_regs.h"

namespace rtgs::firmware {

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

PluginContext::PluginContext(platform::SmCluster& sm, const FirmwarePlugin& plugin, const SmFrameParams* flags,
                             std::function<void(uint32_t)> builtin, std::function<void()> builtin_insert)
    : sm_(sm), plugin_(plugin), flags_(flags), builtin_(std::move(builtin)), builtin_insert_(std::move(builtin_insert)) {
  api_ = rtgs_fw_sm{this, mem_read, mem_write, reg_read, compute, wait_ns, now_ns, write_flag, wait_flag,
                    preprocess_builtin, log_line, insert_builtin};
}

int PluginContext::mem_read(void* ctx, uint64_t a, void* dst, size_t n) {
  return self(ctx).sm_.bus.try_read(a, dst, n) == tlm::TLM_OK_RESPONSE ? 0 : -1;
}
int PluginContext::mem_write(void* ctx, uint64_t a, const void* src, size_t n) {
  return self(ctx).sm_.bus.try_write(a, src, n) == tlm::TLM_OK_RESPONSE ? 0 : -1;
}
uint32_t PluginContext::reg_read(void* ctx, uint32_t off) {
  return off < RTGS_REGS_SIZE ? self(ctx).sm_.bus.read32(RTGS_REGS_BASE + (off & ~3u)) : 0u;
}
void PluginContext::compute(void* ctx, const char* kernel, double ns) {
  if (ns > 0) self(ctx).sm_.compute(kernel ? kernel : "plug-in", ns);
}
void PluginContext::wait_ns(void* ctx, uint64_t ns) {
  auto& bus = self(ctx).sm_.bus;
  bus.advance(sc_core::sc_time(double(ns), sc_core::SC_NS));
  bus.sync();
}
uint64_t PluginContext::now_ns(void* ctx) { return uint64_t(self(ctx).sm_.bus.now().to_seconds() * 1e9 + 0.5); }
int PluginContext::write_flag(void* ctx, uint32_t off, uint32_t it) {
  auto& s = self(ctx);
  if (!s.flags_ || (off != RTGS_FLAG_INPUT_DONE && off != RTGS_FLAG_PRUNING_DONE)) return -1;  // SMs write only these
  platform::write_flag(s.sm_.bus, s.flags_->flags_base, off, {s.flags_->seq, s.flags_->frame, it, 1});
  return 0;
}
int PluginContext::wait_flag(void* ctx, uint32_t off, uint32_t it) {
  auto& s = self(ctx);
  if (!s.flags_) return -1;
  const auto& p = *s.flags_;
  auto g = platform::poll_flag(s.sm_.bus, p.flags_base, off, p.seq, p.frame, it, p.timeout, p.poll, p.poll_max);
  return g.result == platform::FlagWait::Ok        ? RTGS_FW_FLAG_OK
         : g.result == platform::FlagWait::Timeout ? RTGS_FW_FLAG_TIMEOUT
                                                   : RTGS_FW_FLAG_WRONG_FRAME;
}
int PluginContext::insert_builtin(void* ctx) {
  auto& s = self(ctx);
  if (!s.builtin_insert_) return -1;
  try {
    s.builtin_insert_();
    return 0;
  } catch (const std::exception& e) {
    log::get("firmware")->error("{}: built-in insertion failed: {}", s.plugin_.describe(), e.what());
    return -1;
  }
}

int PluginContext::preprocess_builtin(void* ctx, uint32_t it) {
  auto& s = self(ctx);
  if (!s.builtin_) return -1;
  try {
    s.builtin_(it);
    return 0;
  } catch (const std::exception& e) {
    log::get("firmware")->error("{}: built-in preprocessing failed: {}", s.plugin_.describe(), e.what());
    return -1;
  }
}
void PluginContext::log_line(void* ctx, int level, const char* msg) {
  auto lg = log::get("firmware");
  const std::string& who = self(ctx).plugin_.name();
  const char* m = msg ? msg : "";
  switch (level) {
    case 0: lg->debug("{}: {}", who, m); break;
    case 1: lg->info("{}: {}", who, m); break;
    case 2: lg->warn("{}: {}", who, m); break;
    default: lg->error("{}: {}", who, m); break;
  }
}

std::string blame_plugin(platform::SmCluster& sm, const SmFrameParams& p, const FirmwarePlugin& plugin,
                         const std::string& sm_error) {
  auto& bus = sm.bus;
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
                              plugin.describe(), platform::flag_name(off), p.frame, it,
                              std::round(p.timeout.to_seconds() * 1e9) / 1e3);
  if (!sm_error.empty()) m += "; the plug-in: " + sm_error;
  return m;
}

}  // namespace rtgs::firmware

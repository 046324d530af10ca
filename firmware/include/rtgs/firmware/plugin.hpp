// Firmware plug-ins (rtgs_firmware.h): loading one, and the rtgs_fw_sm a plug-in's callbacks
// get on the SM stand-in (timed memory, registers, flags, compute, log, the built-in Steps 1-2).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "rtgs/firmware/protocol.hpp"
#include "rtgs/firmware/rtgs_firmware.h"
#include "rtgs/platform/sm_cluster.hpp"

namespace rtgs::firmware {

/// A loaded plug-in (`--firmware lib.so`): the library stays loaded while anything holds it.
class FirmwarePlugin {
 public:
  /// Loads and checks the library; throws std::invalid_argument naming the problem (cannot be
  /// loaded, no rtgs_firmware_plugin symbol, another ABI version, no name).
  static std::shared_ptr<FirmwarePlugin> load(const std::string& path);
  ~FirmwarePlugin();
  FirmwarePlugin(const FirmwarePlugin&) = delete;
  FirmwarePlugin& operator=(const FirmwarePlugin&) = delete;
  const rtgs_fw_plugin& abi() const { return *abi_; }
  const std::string& name() const { return name_; }
  const std::string& path() const { return path_; }
  /// "firmware plug-in 'name' (path)" for messages.
  std::string describe() const;

 private:
  FirmwarePlugin() = default;
  void* handle_ = nullptr;
  const rtgs_fw_plugin* abi_ = nullptr;
  std::string name_, path_;
};

/// The rtgs_fw_sm of one frame's SM side. `flags`: the frame's flag parameters (null: the
/// frame loop is the built-in one and write_flag / wait_flag return -1). `builtin`: the
/// built-in Steps 1-2 behind preprocess_builtin (throws on failure).
class PluginContext {
 public:
  PluginContext(platform::SmCluster& sm, const FirmwarePlugin& plugin, const SmFrameParams* flags,
                std::function<void(uint32_t)> builtin, std::function<void()> builtin_insert = {});
  const rtgs_fw_sm* api() const { return &api_; }

 private:
  static PluginContext& self(void* ctx) { return *static_cast<PluginContext*>(ctx); }
  static int mem_read(void* ctx, uint64_t a, void* dst, size_t n);
  static int mem_write(void* ctx, uint64_t a, const void* src, size_t n);
  static uint32_t reg_read(void* ctx, uint32_t off);
  static void compute(void* ctx, const char* kernel, double ns);
  static void wait_ns(void* ctx, uint64_t ns);
  static uint64_t now_ns(void* ctx);
  static int write_flag(void* ctx, uint32_t off, uint32_t it);
  static int wait_flag(void* ctx, uint32_t off, uint32_t it);
  static int preprocess_builtin(void* ctx, uint32_t it);
  static void log_line(void* ctx, int level, const char* msg);
  static int insert_builtin(void* ctx);
  platform::SmCluster& sm_;
  const FirmwarePlugin& plugin_;
  const SmFrameParams* flags_;
  std::function<void(uint32_t)> builtin_;
  std::function<void()> builtin_insert_;
  rtgs_fw_sm api_{};
};

/// After a plug-in's frame: when the device gave up waiting for a flag the SM side owes it
/// (Input_done, pruning_done), the message naming the plug-in; else `sm_error` unchanged.
/// Waits (polling the device) until the device has run the frame of `p.seq` and left it.
std::string blame_plugin(platform::SmCluster& sm, const SmFrameParams& p, const FirmwarePlugin& plugin,
                         const std::string& sm_error);

}  // namespace rtgs::firmware

// Host CPU model: one SC_THREAD that runs the host application (the SLAM loop or a test)
// over the RTGS host driver. The driver's rtgs_port is backed by this CPU's bus accesses
// (MMIO to the RTGS registers, loads/stores to shared memory), simulated time and the RTGS
// interrupt line (the driver sleeps on it when interrupts are enabled).
#pragma once

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include <systemc>

#include "rtgs/driver/rtgs_driver.h"
#include "rtgs/platform/bus_master.hpp"
#include "rtgs/platform/timed_value.hpp"
#include "rtgs/platform/timeline.hpp"

namespace rtgs::platform {

class HostCpu : public sc_core::sc_module {
 public:
  BusMaster bus;
  /// The RTGS interrupt line (bound by the SoC to the controller's irq).
  sc_core::sc_in<bool> irq;
  /// The application; runs once in the CPU's thread, from time 0.
  std::function<void(HostCpu&)> app;
  /// Stop the simulation when the application returns (default).
  bool stop_when_done = true;

  HostCpu(sc_core::sc_module_name name, uint64_t regs_base);

  /// The driver port (valid for the lifetime of this module).
  const rtgs_port* port() const { return &port_; }
  uint64_t regs_base() const { return regs_base_; }
  bool finished() const { return finished_; }
  /// VCD `host.driver_call`: the driver call in progress (kDriverCall*; 0 none), at the host's
  /// local time (the driver's tracepoints).
  TimedValue traced_call;
  enum : uint32_t { kDriverCallNone = 0, kDriverCallExecute = 1, kDriverCallCheckStatus = 2,
                    kDriverCallCheckStatusBlocking = 3, kDriverCallOther = 4 };
  static const char* driver_call_name(uint32_t code);

 private:
  void thread();
  static int reg_read(void* ctx, uint32_t off, uint32_t* v);
  static int reg_write(void* ctx, uint32_t off, uint32_t v);
  static int mem_read(void* ctx, uint64_t addr, void* dst, size_t len);
  static int mem_write(void* ctx, uint64_t addr, const void* src, size_t len);
  static void wait_ns(void* ctx, uint64_t ns);
  static int wait_irq(void* ctx, uint64_t timeout_ns);
  static uint64_t now_ns(void* ctx);
  static void trace(void* ctx, const char* what, int begin);

  TrackRef tl_{"host CPU", "driver", 0};
  std::vector<std::pair<const char*, sc_core::sc_time>> open_calls_;  // traced driver calls in progress
  uint64_t regs_base_;
  rtgs_port port_{};
  bool finished_ = false;
};

}  // namespace rtgs::platform

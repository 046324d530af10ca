// The SoC top level: host CPU, SM stand-in and the RTGS accelerator as initiators on a TLM
// router whose decode table comes from memory_map.yaml; the shared L2 in front of LPDDR5
// DRAM; the RTGS register block as an MMIO target.
#pragma once

#include <memory>

#include <systemc>

#include "rtgs/common/config.hpp"
#include "rtgs/common/log.hpp"
#include "rtgs/modules/accelerator.hpp"
#include "rtgs/modules/controller.hpp"
#include "rtgs/platform/cache.hpp"
#include "rtgs/platform/dram.hpp"
#include "rtgs/platform/host_cpu.hpp"
#include "rtgs/platform/mmio_trace.hpp"
#include "rtgs/platform/router.hpp"
#include "rtgs/platform/sm_cluster.hpp"

namespace rtgs::soc {

class Soc : public sc_core::sc_module {
 public:
  explicit Soc(sc_core::sc_module_name name, const Config& cfg);

  const Config& cfg;
  platform::Router router;
  platform::Cache l2;
  platform::Dram dram;
  platform::HostCpu host;
  platform::SmCluster sm;
  modules::Controller rtgs;
  modules::Accelerator accel;  ///< the RTGS units; the controller's default frame engine
  platform::FlagFault flag_fault;  ///< fault.corrupt_flag (the SMs' and the device's flag writes)

  /// --trace-mmio: every register access, device state change and flag-buffer write from now on
  /// goes to `trace`. The `mmio` log category at debug level shows the same events
  /// (`--log mmio=debug`).
  void trace_mmio(std::unique_ptr<platform::MmioTrace> trace);

  /// Functional (untimed) access to DRAM contents for loaders and checks.
  void mem_write(uint64_t addr, const void* src, size_t len);
  void mem_read(uint64_t addr, void* dst, size_t len);
  /// The same access in place: [addr, addr + len) of DRAM (throws outside DRAM).
  uint8_t* mem_ptr(uint64_t addr, size_t len);
  bool in_dram(uint64_t addr, size_t len) const;

 private:
  void instrument_mmio();  // the hooks behind trace_mmio and the mmio log
  bool mmio_debug() const;
  std::unique_ptr<platform::MmioTrace> mmio_trace_;
  std::shared_ptr<spdlog::logger> mmio_log_;
};

}  // namespace rtgs::soc

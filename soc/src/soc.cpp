#include "rtgs/soc/soc.hpp"

#include <algorithm>
#include <cstring>

#include <fmt/format.h>

#include "rtgs/common/log.hpp"
#include "rtgs/platform/flags.hpp"
#include "rtgs/platform/sim.hpp"
#include "rtgs/rtgs_regs.h"

namespace rtgs::soc {

namespace {
constexpr unsigned kPortL2 = 0, kPortRegs = 1;
}

Soc::Soc(sc_core::sc_module_name name, const Config& c)
    : sc_module(name),
      cfg((platform::sim_setup(c), c)),
      router("router", sc_core::sc_time(c.noc.latency_cycles * 1e3 / c.clock.freq_mhz, sc_core::SC_NS)),
      l2("l2", platform::Cache::l2_params(c)),
      dram("dram", c, c.sim.dmi),
      host("host", RTGS_REGS_BASE),
      sm("sm", c),
      rtgs("rtgs", c, RTGS_DRAM_BASE,
           std::min<uint64_t>(RTGS_DRAM_SIZE, uint64_t(c.dram.size_mb) * 1024 * 1024)),
      accel("accel", c) {
  // Targets, in port order.
  router.init.bind(l2.socket);
  router.init.bind(rtgs.regs.socket);
  l2.mem.bind(dram.socket);
  // Initiators.
  host.bus.socket.bind(router.targ);
  sm.bus.socket.bind(router.targ);
  rtgs.bus.socket.bind(router.targ);
  accel.gsc.mem.bind(router.targ);
  rtgs.set_engine(&accel);
  // The accelerator's share of the memory system's actions: what the L2 and the DRAM count for
  // its initiator (its units' traffic through the Gaussian Sharing Cache, the controller's).
  accel.set_memory_probe([this, burst = uint64_t(c.dram.burst_bytes)] {
    timing::MemoryActions m;
    const auto& l = l2.stats();
    const auto& li = l.initiator(platform::kInitRtgs);
    m.l2_line_accesses = (li.line_hits + li.line_misses) * l.sample;
    m.l2_fills = li.line_misses * l.sample;
    m.l2_writebacks = li.writebacks * l.sample;
    m.l2_atomics = l.atomic_ops;
    m.l2_bytes = li.bytes_read + li.bytes_written;
    const auto& di = dram.stats().initiator(platform::kInitRtgs);
    m.dram_read_bursts = (di.bytes_read + burst - 1) / burst;
    m.dram_write_bursts = (di.bytes_written + burst - 1) / burst;
    m.dram_activates = di.activates;
    m.dram_bytes = di.bytes_read + di.bytes_written;
    return m;
  });
  host.irq.bind(rtgs.irq);
  // Decode table from memory_map.yaml.
#define RTGS_X(rname, base, size, target, desc) \
  router.map(#rname, base, std::string(#target) == "regs" ? size : std::min<uint64_t>(size, uint64_t(c.dram.size_mb) << 20), \
             std::string(#target) == "regs" ? kPortRegs : kPortL2);
  RTGS_REGION_TABLE(RTGS_X)
#undef RTGS_X
  // The device's protocol checker sees every access to the flag buffers (docs/protocol.md),
  // and so do the register trace and the mmio log.
  router.watch(RTGS_FLAGS_BASE, RTGS_FLAGS_BASE + RTGS_FLAGS_SIZE - 1,
               [this](const tlm::tlm_generic_payload& tx, int who) {
                 rtgs.observe_flags(tx, who);
                 if (!tx.is_write() || (!mmio_trace_ && !mmio_debug())) return;
                 const uint64_t a = tx.get_address() - RTGS_FLAGS_BASE;
                 if (a % 4 != 0 || tx.get_data_length() % 4 != 0) return;
                 const char* fname = platform::flag_name(uint32_t(a & ~uint64_t(15)));
                 uint32_t w[4] = {};
                 const unsigned n = unsigned(std::min<uint64_t>(4, tx.get_data_length() / 4));
                 std::memcpy(w, tx.get_data_ptr(), n * 4);
                 const auto at = sc_core::sc_time_stamp();
                 if (mmio_trace_) mmio_trace_->flag(at, who, fname, unsigned((a % 16) / 4), w, n);
                 if (mmio_debug()) mmio_log_->debug("{} W flag {} +{} ({} words)", platform::initiator_name(who), fname, a % 16, n);
               });
  mmio_log_ = rtgs::log::get("mmio");
  if (mmio_debug()) instrument_mmio();
  // Injected faults (fault.*; docs/bad-input.md).
  if (c.fault.drop_interrupts) rtgs.drop_interrupts(true);
  if (c.fault.dram_error_addr >= 0)
    dram.inject_error(uint64_t(c.fault.dram_error_addr),
                      uint64_t(c.fault.dram_error_addr) + uint64_t(c.fault.dram_error_bytes) - 1,
                      tlm::TLM_GENERIC_ERROR_RESPONSE);
  if (c.fault.corrupt_flag != "none") {
    flag_fault.on = true;
    flag_fault.frame = uint32_t(c.fault.corrupt_flag_frame);
    flag_fault.offset = c.fault.corrupt_flag == "input_done"       ? RTGS_FLAG_INPUT_DONE
                        : c.fault.corrupt_flag == "gradient_ready" ? RTGS_FLAG_GRADIENT_READY
                                                                   : RTGS_FLAG_PRUNING_DONE;
    sm.bus.flag_fault = &flag_fault;
    rtgs.bus.flag_fault = &flag_fault;
  }
}

void Soc::trace_mmio(std::unique_ptr<platform::MmioTrace> trace) {
  mmio_trace_ = std::move(trace);
  instrument_mmio();
}

bool Soc::mmio_debug() const { return mmio_log_ && mmio_log_->should_log(spdlog::level::debug); }

void Soc::instrument_mmio() {
  rtgs.regs.set_observer([this](const platform::Register* r, const tlm::tlm_generic_payload& tx, uint32_t value,
                                const sc_core::sc_time& at, const char* why) {
    const int who = platform::initiator_of(tx);
    const bool debug = mmio_debug();
    if (!r) {
      const std::string text = fmt::format("refused {} at register offset 0x{:x}: {}", tx.is_write() ? "write" : "read",
                                           tx.get_address(), why ? why : "?");
      if (mmio_trace_) mmio_trace_->note(at, platform::initiator_name(who), text);
      if (debug) mmio_log_->debug("{} {}", platform::initiator_name(who), text);
      return;
    }
    if (mmio_trace_) mmio_trace_->reg(at, who, tx.is_write(), r->name(), value, r->get());
    if (debug)
      mmio_log_->debug("{} {} {} 0x{:08x}", platform::initiator_name(who), tx.is_write() ? "W" : "R", r->name(), value);
  });
  rtgs.on_state_change = [this](const std::string& text) {
    if (mmio_trace_) mmio_trace_->note(sc_core::sc_time_stamp(), "rtgs", text);
    if (mmio_debug()) mmio_log_->debug("rtgs = {}", text);
  };
}

bool Soc::in_dram(uint64_t addr, size_t len) const {
  const uint64_t off = addr - RTGS_DRAM_BASE;  // below the base, off wraps and fails the test
  return off <= dram.size() && len <= dram.size() - off;
}

// Back-door access to the DRAM store (the L2 holds tags only, so DRAM is always current).
void Soc::mem_write(uint64_t addr, const void* src, size_t len) {
  if (!in_dram(addr, len))
    throw std::out_of_range(fmt::format("soc: functional write of {} bytes at 0x{:x} outside DRAM", len, addr));
  std::memcpy(dram.data() + (addr - RTGS_DRAM_BASE), src, len);
}

uint8_t* Soc::mem_ptr(uint64_t addr, size_t len) {
  if (!in_dram(addr, len))
    throw std::out_of_range(fmt::format("soc: functional access of {} bytes at 0x{:x} outside DRAM", len, addr));
  return dram.data() + (addr - RTGS_DRAM_BASE);
}

void Soc::mem_read(uint64_t addr, void* dst, size_t len) {
  if (!in_dram(addr, len))
    throw std::out_of_range(fmt::format("soc: functional read of {} bytes at 0x{:x} outside DRAM", len, addr));
  std::memcpy(dst, dram.data() + (addr - RTGS_DRAM_BASE), len);
}

}  // namespace rtgs::soc

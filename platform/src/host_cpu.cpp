#include "rtgs/platform/host_cpu.hpp"

#include <cstring>

#include "rtgs/common/log.hpp"
#include "rtgs/platform/sim_stats.hpp"

namespace rtgs::platform {

HostCpu::HostCpu(sc_core::sc_module_name name, uint64_t regs_base)
    : sc_module(name), bus(std::string(this->name()), kInitHost), irq("irq"), regs_base_(regs_base) {
  port_.ctx = this;
  port_.reg_read = &HostCpu::reg_read;
  port_.reg_write = &HostCpu::reg_write;
  port_.mem_read = &HostCpu::mem_read;
  port_.mem_write = &HostCpu::mem_write;
  port_.wait_ns = &HostCpu::wait_ns;
  port_.now_ns = &HostCpu::now_ns;
  port_.wait_irq = &HostCpu::wait_irq;
  port_.trace = &HostCpu::trace;
  SC_THREAD(thread);
}

void HostCpu::thread() {
  if (app) app(*this);
  bus.sync();
  finished_ = true;
  if (stop_when_done) sc_core::sc_stop();
}

int HostCpu::reg_read(void* ctx, uint32_t off, uint32_t* v) {
  auto* self = static_cast<HostCpu*>(ctx);
  return self->bus.try_read(self->regs_base_ + off, v, 4) == tlm::TLM_OK_RESPONSE ? 0 : -1;
}
int HostCpu::reg_write(void* ctx, uint32_t off, uint32_t v) {
  auto* self = static_cast<HostCpu*>(ctx);
  // MMIO writes are synchronising: the device must see them at the right time.
  int rc = self->bus.try_write(self->regs_base_ + off, &v, 4) == tlm::TLM_OK_RESPONSE ? 0 : -1;
  self->bus.sync();
  return rc;
}
int HostCpu::mem_read(void* ctx, uint64_t addr, void* dst, size_t len) {
  return static_cast<HostCpu*>(ctx)->bus.try_read(addr, dst, len) == tlm::TLM_OK_RESPONSE ? 0 : -1;
}
int HostCpu::mem_write(void* ctx, uint64_t addr, const void* src, size_t len) {
  return static_cast<HostCpu*>(ctx)->bus.try_write(addr, src, len) == tlm::TLM_OK_RESPONSE ? 0 : -1;
}
void HostCpu::wait_ns(void* ctx, uint64_t ns) {
  auto* self = static_cast<HostCpu*>(ctx);
  self->bus.advance(sc_core::sc_time(double(ns), sc_core::SC_NS));
  self->bus.sync();
}
int HostCpu::wait_irq(void* ctx, uint64_t timeout_ns) {
  auto* self = static_cast<HostCpu*>(ctx);
  self->bus.sync();
  if (self->irq.read()) return 1;
  const sc_core::sc_time t0 = sc_core::sc_time_stamp();
  sim_wait(sc_core::sc_time(double(timeout_ns), sc_core::SC_NS), self->irq.posedge_event());
  if (Timeline* tl = timeline_recording()) tl->slice(self->tl_.id(*tl), "sleep on the interrupt line", t0, sc_core::sc_time_stamp());
  return self->irq.read() ? 1 : 0;
}

const char* HostCpu::driver_call_name(uint32_t code) {
  switch (code) {
    case kDriverCallNone: return "-";
    case kDriverCallExecute: return "RTGS_execute";
    case kDriverCallCheckStatus: return "RTGS_check_status";
    case kDriverCallCheckStatusBlocking: return "RTGS_check_status (blocking)";
    default: return "other";
  }
}

namespace {
uint32_t call_code(const char* what) {
  for (uint32_t c = HostCpu::kDriverCallExecute; c < HostCpu::kDriverCallOther; ++c)
    if (std::strcmp(what, HostCpu::driver_call_name(c)) == 0) return c;
  return HostCpu::kDriverCallOther;
}
}  // namespace

void HostCpu::trace(void* ctx, const char* what, int begin) {
  auto* self = static_cast<HostCpu*>(ctx);
  if (begin) {
    self->open_calls_.emplace_back(what, self->bus.now());
    self->traced_call.set(call_code(what), self->bus.now());
    return;
  }
  if (self->open_calls_.empty()) return;
  const auto [name, t0] = self->open_calls_.back();
  self->open_calls_.pop_back();
  self->traced_call.set(self->open_calls_.empty() ? kDriverCallNone : call_code(self->open_calls_.back().first),
                        self->bus.now());
  if (Timeline* tl = timeline_recording()) tl->slice(self->tl_.id(*tl), name, t0, self->bus.now());
}

uint64_t HostCpu::now_ns(void* ctx) {
  return uint64_t(static_cast<HostCpu*>(ctx)->bus.now().to_seconds() * 1e9 + 0.5);
}

}  // namespace rtgs::platform

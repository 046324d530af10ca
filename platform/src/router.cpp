#include "rtgs/platform/router.hpp"

#include <fmt/format.h>

#include "rtgs/common/log.hpp"

namespace rtgs::platform {

Router::Router(sc_core::sc_module_name name, sc_core::sc_time latency)
    : sc_module(name), targ("targ"), init("init"), latency_(latency) {
  targ.register_b_transport(this, &Router::b_transport);
  targ.register_get_direct_mem_ptr(this, &Router::get_direct_mem_ptr);
  targ.register_transport_dbg(this, &Router::transport_dbg);
  init.register_invalidate_direct_mem_ptr(this, &Router::invalidate_direct_mem_ptr);
}

void Router::map(const std::string& name, uint64_t base, uint64_t size, unsigned port) {
  if (size == 0) throw std::invalid_argument(fmt::format("router {}: region {} has size 0", this->name(), name));
  for (const auto& r : regions_)
    if (base < r.base + r.size && r.base < base + size)
      throw std::invalid_argument(
          fmt::format("router {}: region {} overlaps region {}", this->name(), name, r.name));
  regions_.push_back({name, base, size, port});
}

const Router::Region* Router::decode(uint64_t addr) const {
  for (const auto& r : regions_)
    if (addr >= r.base && addr - r.base < r.size) return &r;
  return nullptr;
}

void Router::b_transport(int, tlm::tlm_generic_payload& tx, sc_core::sc_time& delay) {
  const uint64_t addr = tx.get_address();
  const int who = initiator_of(tx);
  const int slot = (who >= 0 && who < kInitCount) ? who : kInitCount;
  const Region* r = decode(addr);
  if (!r || tx.get_data_length() > r->size - (addr - r->base)) {
    ++stats_.unmapped;
    rtgs::log::get(name())->warn("unmapped {} of {} bytes at 0x{:x} from {}", tx.is_read() ? "read" : "write",
                                 tx.get_data_length(), addr, initiator_name(who));
    tx.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    return;
  }
  for (const Watch& w : watches_)
    if (addr <= w.hi && addr + tx.get_data_length() > w.lo) w.fn(tx, who);
  ++stats_.transactions[slot];
  // The bytes the transaction moves: a gather's pieces (not its address extent), times the
  // lines a set-sampled cache's fill or write-back stands for.
  const GatherExtension* g = extension_of<GatherExtension>(tx);
  stats_.bytes[slot] += (g != nullptr ? g->summary().bytes : tx.get_data_length()) * weight_of(tx);
  delay += latency_;
  tx.set_address(addr - r->base);
  init[r->port]->b_transport(tx, delay);
  tx.set_address(addr);
}

bool Router::get_direct_mem_ptr(int, tlm::tlm_generic_payload& tx, tlm::tlm_dmi& dmi) {
  const uint64_t addr = tx.get_address();
  const Region* r = decode(addr);
  if (!r) return false;
  tx.set_address(addr - r->base);
  bool ok = init[r->port]->get_direct_mem_ptr(tx, dmi);
  tx.set_address(addr);
  if (ok) {
    // Translate back to interconnect addresses and clip to the region.
    uint64_t s = dmi.get_start_address() + r->base;
    uint64_t e = dmi.get_end_address() + r->base;
    const uint64_t rend = r->base + r->size - 1;
    if (s < r->base) {
      dmi.set_dmi_ptr(dmi.get_dmi_ptr() + (r->base - s));
      s = r->base;
    }
    if (e > rend) e = rend;
    dmi.set_start_address(s);
    dmi.set_end_address(e);
  }
  return ok;
}

unsigned Router::transport_dbg(int, tlm::tlm_generic_payload& tx) {
  const uint64_t addr = tx.get_address();
  const Region* r = decode(addr);
  if (!r) return 0;
  tx.set_address(addr - r->base);
  unsigned n = init[r->port]->transport_dbg(tx);
  tx.set_address(addr);
  return n;
}

void Router::invalidate_direct_mem_ptr(int port, sc_dt::uint64 start, sc_dt::uint64 end) {
  for (const auto& r : regions_) {
    if (int(r.port) != port) continue;
    const uint64_t s = r.base + start;
    const uint64_t e = (end >= r.size - 1) ? r.base + r.size - 1 : r.base + end;
    for (unsigned i = 0; i < targ.size(); ++i) targ[i]->invalidate_direct_mem_ptr(s, e);
  }
}

}  // namespace rtgs::platform

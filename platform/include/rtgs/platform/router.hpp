// Interconnect: a TLM-2.0 LT router with an address map. Any number of initiators bind to
// `targ`, targets to `init`; regions map [base, base+size) to an initiator-socket index and
// the router forwards with the address made region-relative. Unmapped accesses get
// TLM_ADDRESS_ERROR_RESPONSE. DMI and debug transport are forwarded with address translation.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <systemc>
#include <tlm>
#include <tlm_utils/multi_passthrough_initiator_socket.h>
#include <tlm_utils/multi_passthrough_target_socket.h>

#include "rtgs/platform/tlm_ext.hpp"

namespace rtgs::platform {

class Router : public sc_core::sc_module {
 public:
  tlm_utils::multi_passthrough_target_socket<Router> targ;     // initiators bind here
  tlm_utils::multi_passthrough_initiator_socket<Router> init;  // targets bind here

  struct Region {
    std::string name;
    uint64_t base = 0, size = 0;
    unsigned port = 0;  // index of the init socket binding
  };

  /// `latency` is added to every forwarded transaction (the interconnect hop).
  Router(sc_core::sc_module_name name, sc_core::sc_time latency = sc_core::SC_ZERO_TIME);

  /// Map [base, base+size) to init port `port` (the port-th target bound to `init`).
  void map(const std::string& name, uint64_t base, uint64_t size, unsigned port);
  const std::vector<Region>& regions() const { return regions_; }
  /// Region containing addr, or nullptr.
  const Region* decode(uint64_t addr) const;

  /// Observe the transactions that touch [lo, hi] (bus addresses; VP instrumentation, e.g. the
  /// device's protocol checker watching the flag buffers): called before forwarding, with the
  /// initiator id (InitiatorId, or -1).
  using Watcher = std::function<void(const tlm::tlm_generic_payload& tx, int initiator)>;
  void watch(uint64_t lo, uint64_t hi, Watcher fn) { watches_.push_back({lo, hi, std::move(fn)}); }

  /// Per initiator (InitiatorId; the last slot: unknown). bytes: what the transactions move (a
  /// gather's pieces, not its extent; a sampled cache's fills and write-backs times their weight).
  struct Stats {
    uint64_t transactions[kInitCount + 1] = {};
    uint64_t bytes[kInitCount + 1] = {};
    uint64_t unmapped = 0;
  };
  const Stats& stats() const { return stats_; }

 private:
  void b_transport(int id, tlm::tlm_generic_payload& tx, sc_core::sc_time& delay);
  bool get_direct_mem_ptr(int id, tlm::tlm_generic_payload& tx, tlm::tlm_dmi& dmi);
  unsigned transport_dbg(int id, tlm::tlm_generic_payload& tx);
  void invalidate_direct_mem_ptr(int port, sc_dt::uint64 start, sc_dt::uint64 end);

  std::vector<Region> regions_;
  struct Watch {
    uint64_t lo, hi;
    Watcher fn;
  };
  std::vector<Watch> watches_;
  sc_core::sc_time latency_;
  Stats stats_;
};

}  // namespace rtgs::platform

// Functional memory target (TLM-2.0 LT): byte-addressed storage with per-access read/write
// latency, DMI for back-door access and TLM error responses for bad accesses. It is the
// backing store of the DRAM model and the simplest target for tests.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_target_socket.h>

namespace rtgs::platform {

class Memory : public sc_core::sc_module {
 public:
  tlm_utils::simple_target_socket<Memory> socket;

  Memory(sc_core::sc_module_name name, uint64_t size_bytes, sc_core::sc_time read_latency,
         sc_core::sc_time write_latency, bool allow_dmi = true);

  uint64_t size() const { return storage_.size(); }
  uint8_t* data() { return storage_.data(); }

  struct Stats {
    uint64_t reads = 0, writes = 0, bytes_read = 0, bytes_written = 0, errors = 0, dmi_grants = 0;
  };
  const Stats& stats() const { return stats_; }

 private:
  void b_transport(tlm::tlm_generic_payload& tx, sc_core::sc_time& delay);
  bool get_direct_mem_ptr(tlm::tlm_generic_payload& tx, tlm::tlm_dmi& dmi);
  unsigned transport_dbg(tlm::tlm_generic_payload& tx);
  bool check(tlm::tlm_generic_payload& tx);

  std::vector<uint8_t> storage_;
  sc_core::sc_time read_latency_, write_latency_;
  bool allow_dmi_;
  Stats stats_;
};

}  // namespace rtgs::platform

// Test initiator for the memory-system tests: single timed accesses and pipelined streams
// (a DMA-like engine with a window of outstanding requests under a quantum keeper).
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <vector>

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/tlm_quantumkeeper.h>

#include "rtgs/platform/tlm_ext.hpp"

namespace rtgs_test {

struct StreamResult {
  sc_core::sc_time first_issue, last_done;  // absolute
  uint64_t bytes = 0, requests = 0;
  bool ok = true;
  double gbps() const {
    const double s = (last_done - first_issue).to_seconds();
    return s > 0 ? double(bytes) / s / 1e9 : 0.0;
  }
};

struct MemProbe : sc_core::sc_module {
  tlm_utils::simple_initiator_socket<MemProbe> socket;
  std::function<void(MemProbe&)> body;
  int id;
  unsigned invalidations = 0;
  bool ran = false;
  bool last_dmi_hint = false;  // DMI-allowed hint of the last transaction

  explicit MemProbe(sc_core::sc_module_name n, int initiator_id = rtgs::platform::kNoInitiator)
      : sc_module(n), socket("socket"), id(initiator_id) {
    socket.register_invalidate_direct_mem_ptr(this, &MemProbe::invalidate);
    SC_THREAD(run);
  }
  void run() {
    if (body) body(*this);
    ran = true;
  }
  void invalidate(sc_dt::uint64, sc_dt::uint64) { ++invalidations; }

  /// b_transport with the given annotated delay (updated in place); returns the response.
  tlm::tlm_response_status access(tlm::tlm_command cmd, uint64_t addr, void* data, unsigned len,
                                  sc_core::sc_time& delay, unsigned char* byte_enables = nullptr,
                                  unsigned streaming_width = 0) {
    tlm::tlm_generic_payload tx;
    rtgs::platform::setup_payload(tx, cmd, addr, data, len);
    if (byte_enables != nullptr) {
      tx.set_byte_enable_ptr(byte_enables);
      tx.set_byte_enable_length(len);
    }
    if (streaming_width != 0) tx.set_streaming_width(streaming_width);
    rtgs::platform::InitiatorExtension ext;
    ext.id = id;
    if (id != rtgs::platform::kNoInitiator) tx.set_extension(&ext);
    socket->b_transport(tx, delay);
    if (id != rtgs::platform::kNoInitiator) tx.clear_extension(&ext);
    last_dmi_hint = tx.is_dmi_allowed();
    return tx.get_response_status();
  }
  /// One access issued now with zero offset; returns its latency and waits it out.
  sc_core::sc_time latency(tlm::tlm_command cmd, uint64_t addr, unsigned len,
                           tlm::tlm_response_status* status = nullptr) {
    std::vector<uint8_t> buf(len);
    sc_core::sc_time d = sc_core::SC_ZERO_TIME;
    const tlm::tlm_response_status s = access(cmd, addr, buf.data(), len, d);
    if (status != nullptr) *status = s;
    wait(d);
    return d;
  }
  sc_core::sc_time read_latency(uint64_t addr, unsigned len) { return latency(tlm::TLM_READ_COMMAND, addr, len); }
  sc_core::sc_time write_latency(uint64_t addr, unsigned len) { return latency(tlm::TLM_WRITE_COMMAND, addr, len); }

  /// Stream `data` to/from [base, base + size) in `burst`-byte requests with up to
  /// `outstanding` requests in flight: request i issues at max(issue of i-1, completion of
  /// i-outstanding). Local time is kept in a quantum keeper; ends synchronised to the last
  /// completion.
  StreamResult stream(tlm::tlm_command cmd, uint64_t base, std::vector<uint8_t>& data, unsigned burst,
                      unsigned outstanding) {
    using sc_core::sc_time;
    StreamResult r;
    tlm_utils::tlm_quantumkeeper qk;
    qk.reset();
    std::vector<sc_time> done(outstanding, sc_core::SC_ZERO_TIME);
    r.first_issue = sc_core::sc_time_stamp();
    r.last_done = r.first_issue;
    for (uint64_t off = 0; off < data.size(); off += burst, ++r.requests) {
      const sc_time slot = done[r.requests % outstanding];
      if (slot > qk.get_current_time()) qk.set(slot - sc_core::sc_time_stamp());
      sc_time d = qk.get_local_time();
      const auto len = unsigned(std::min<uint64_t>(burst, data.size() - off));
      if (access(cmd, base + off, data.data() + off, len, d) != tlm::TLM_OK_RESPONSE) r.ok = false;
      const sc_time complete = sc_core::sc_time_stamp() + d;
      done[r.requests % outstanding] = complete;
      r.last_done = std::max(r.last_done, complete);
      r.bytes += len;
      if (qk.need_sync()) qk.sync();
    }
    qk.set(r.last_done - sc_core::sc_time_stamp());
    qk.sync();
    return r;
  }
};

}  // namespace rtgs_test

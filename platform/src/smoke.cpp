#include "rtgs/platform/smoke.hpp"

#include <vector>

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/tlm_quantumkeeper.h>

#include "rtgs/common/log.hpp"
#include "rtgs/platform/memory.hpp"
#include "rtgs/platform/sim.hpp"

namespace rtgs::platform {
namespace {

class StreamInitiator : public sc_core::sc_module {
 public:
  tlm_utils::simple_initiator_socket<StreamInitiator> socket;
  SmokeResult result;

  StreamInitiator(sc_core::sc_module_name n, uint64_t bytes, unsigned burst, sc_core::sc_time first_beat)
      : sc_module(n), socket("socket"), bytes_(bytes), burst_(burst), first_beat_(first_beat) {
    SC_THREAD(run);
  }

 private:
  void transfer(tlm::tlm_command cmd, uint64_t addr, uint8_t* data, unsigned len) {
    tlm::tlm_generic_payload tx;
    tx.set_command(cmd);
    tx.set_address(addr);
    tx.set_data_ptr(data);
    tx.set_data_length(len);
    tx.set_streaming_width(len);
    tx.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    sc_core::sc_time delay = qk_.get_local_time();
    socket->b_transport(tx, delay);
    if (tx.is_response_error())
      SC_REPORT_ERROR(name(), ("transaction failed: " + tx.get_response_string()).c_str());
    qk_.set(delay);
    if (qk_.need_sync()) qk_.sync();
    ++result.transactions;
  }

  void run() {
    auto lg = rtgs::log::get(name());
    std::vector<uint8_t> out(bytes_), back(bytes_);
    for (uint64_t i = 0; i < bytes_; ++i) out[i] = uint8_t((i * 2654435761u) >> 24);
    qk_.reset();
    qk_.inc(first_beat_);
    for (uint64_t a = 0; a < bytes_; a += burst_)
      transfer(tlm::TLM_WRITE_COMMAND, a, out.data() + a, unsigned(std::min<uint64_t>(burst_, bytes_ - a)));
    qk_.inc(first_beat_);
    for (uint64_t a = 0; a < bytes_; a += burst_)
      transfer(tlm::TLM_READ_COMMAND, a, back.data() + a, unsigned(std::min<uint64_t>(burst_, bytes_ - a)));
    qk_.sync();
    result.bytes = bytes_;
    result.data_ok = (out == back);
    result.sim_seconds = sc_core::sc_time_stamp().to_seconds();
    result.achieved_gbps = result.sim_seconds > 0 ? 2.0 * double(bytes_) / result.sim_seconds / 1e9 : 0;
    lg->info("streamed {} bytes in {} transactions, {:.2f} GB/s", bytes_, result.transactions,
             result.achieved_gbps);
  }

  uint64_t bytes_;
  unsigned burst_;
  sc_core::sc_time first_beat_;
  tlm_utils::tlm_quantumkeeper qk_;
};

}  // namespace

SmokeResult run_smoke(const Config& cfg, uint64_t bytes, unsigned burst_bytes) {
  sim_setup(cfg);
  // A pipelined stream: each burst occupies the bus for bytes / peak bandwidth; the access
  // latency is paid once per direction (the first beat), later ones overlap.
  const double burst_ns = double(burst_bytes) / cfg.dram.peak_gbps;  // bytes / (GB/s) = ns
  const sc_core::sc_time occupancy(burst_ns, sc_core::SC_NS);
  Memory mem("dram", bytes, occupancy, occupancy, cfg.sim.dmi);
  StreamInitiator init("dma", bytes, burst_bytes, sc_core::sc_time(cfg.dram.latency_ns, sc_core::SC_NS));
  init.socket.bind(mem.socket);
  sc_core::sc_start();
  return init.result;
}

}  // namespace rtgs::platform

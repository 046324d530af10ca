// First TLM test: an initiator and the memory target exchange b_transport reads and writes
// with annotated delay; error responses and DMI.
#include <catch2/catch.hpp>

#include <cstring>
#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>

#include "rtgs/common/config.hpp"
#include "rtgs/platform/memory.hpp"
#include "rtgs/platform/sim.hpp"
#include "rtgs/platform/smoke.hpp"

using namespace sc_core;

namespace {
struct Probe : sc_module {
  tlm_utils::simple_initiator_socket<Probe> socket;
  std::function<void(Probe&)> body;
  explicit Probe(sc_module_name n) : sc_module(n), socket("socket") { SC_THREAD(run); }
  void run() { body(*this); }
  tlm::tlm_response_status access(tlm::tlm_command cmd, uint64_t addr, void* data, unsigned len,
                                  sc_time& delay) {
    tlm::tlm_generic_payload tx;
    tx.set_command(cmd);
    tx.set_address(addr);
    tx.set_data_ptr(static_cast<unsigned char*>(data));
    tx.set_data_length(len);
    tx.set_streaming_width(len);
    tx.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    socket->b_transport(tx, delay);
    return tx.get_response_status();
  }
};
}  // namespace

TEST_CASE("b_transport reads and writes with annotated delay", "[tlm]") {
  rtgs::platform::sim_setup(rtgs::Config{});
  rtgs::platform::Memory mem("mem", 4096, sc_time(10, SC_NS), sc_time(7, SC_NS));
  Probe p("probe");
  p.socket.bind(mem.socket);
  bool ran = false;
  p.body = [&](Probe& self) {
    uint32_t w = 0xdeadbeef, r = 0;
    sc_time d = SC_ZERO_TIME;
    REQUIRE(self.access(tlm::TLM_WRITE_COMMAND, 64, &w, 4, d) == tlm::TLM_OK_RESPONSE);
    CHECK(d == sc_time(7, SC_NS));
    REQUIRE(self.access(tlm::TLM_READ_COMMAND, 64, &r, 4, d) == tlm::TLM_OK_RESPONSE);
    CHECK(d == sc_time(17, SC_NS));
    CHECK(r == 0xdeadbeef);
    wait(d);  // honour the annotation
    CHECK(sc_time_stamp() == sc_time(17, SC_NS));
    // out of range and straddling the end: address errors
    sc_time d2 = SC_ZERO_TIME;
    CHECK(self.access(tlm::TLM_READ_COMMAND, 4096, &r, 4, d2) == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    CHECK(self.access(tlm::TLM_READ_COMMAND, 4094, &r, 4, d2) == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    CHECK(self.access(tlm::TLM_IGNORE_COMMAND, 0, &r, 4, d2) == tlm::TLM_COMMAND_ERROR_RESPONSE);
    CHECK(d2 == SC_ZERO_TIME);
    // DMI pointer sees the written data
    tlm::tlm_generic_payload tx;
    tx.set_address(0);
    tlm::tlm_dmi dmi;
    REQUIRE(self.socket->get_direct_mem_ptr(tx, dmi));
    uint32_t viadmi;
    std::memcpy(&viadmi, dmi.get_dmi_ptr() + 64, 4);
    CHECK(viadmi == 0xdeadbeef);
    ran = true;
  };
  sc_start();
  CHECK(ran);
  CHECK(mem.stats().reads == 1);
  CHECK(mem.stats().writes == 1);
  CHECK(mem.stats().errors == 3);
}

TEST_CASE("DMI can be refused per target", "[tlm]") {
  rtgs::platform::Memory mem("mem", 256, SC_ZERO_TIME, SC_ZERO_TIME, /*allow_dmi=*/false);
  Probe p("probe");
  p.socket.bind(mem.socket);
  bool granted = true;
  p.body = [&](Probe& self) {
    tlm::tlm_generic_payload tx;
    tlm::tlm_dmi dmi;
    granted = self.socket->get_direct_mem_ptr(tx, dmi);
  };
  sc_start();
  CHECK_FALSE(granted);
}

TEST_CASE("smoke run moves data at the configured bandwidth", "[tlm]") {
  rtgs::Config cfg;
  auto r = rtgs::platform::run_smoke(cfg, 64 * 1024, 256);
  CHECK(r.data_ok);
  CHECK(r.transactions == 2 * 64 * 1024 / 256);
  CHECK(r.achieved_gbps > 0.5 * cfg.dram.peak_gbps);
  CHECK(r.achieved_gbps <= cfg.dram.peak_gbps);
}

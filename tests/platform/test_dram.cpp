// DRAM model tests: latency and occupancy, streaming bandwidth, row buffers, errors, faults, DMI.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstring>
#include <numeric>
#include <vector>

#include <systemc>
#include <tlm>

#include "mem_probe.hpp"
#include "rtgs/common/config.hpp"
#include "rtgs/platform/dram.hpp"
#include "rtgs/platform/sim.hpp"

using namespace sc_core;
using rtgs::platform::Dram;
using rtgs_test::MemProbe;

namespace {

// Round numbers: 128 GB/s = 128 B/ns, 16-byte beats, 80 ns latency.
rtgs::Config exact_cfg() {
  rtgs::Config cfg;
  cfg.dram.peak_gbps = 128.0;
  cfg.dram.bus_bits = 128;
  cfg.dram.latency_ns = 80.0;
  cfg.dram.row_miss_ns = 18.0;
  return cfg;
}

void check_stream(unsigned burst, unsigned outstanding) {
  rtgs::Config cfg;  // paper defaults: 104 GB/s, 80 ns
  rtgs::platform::sim_setup(cfg);
  Dram dram("dram", cfg);
  MemProbe p("dma");
  p.socket.bind(dram.socket);
  const uint64_t bytes = 4 << 20;
  rtgs_test::StreamResult wr, rd;
  std::vector<uint8_t> out(bytes), back(bytes, 0);
  for (uint64_t i = 0; i < bytes; ++i) out[i] = uint8_t((i * 2654435761u) >> 24);
  p.body = [&](MemProbe& self) {
    wr = self.stream(tlm::TLM_WRITE_COMMAND, 0x100000, out, burst, outstanding);
    dram.begin_window();
    rd = self.stream(tlm::TLM_READ_COMMAND, 0x100000, back, burst, outstanding);
  };
  sc_start();
  REQUIRE(p.ran);
  CHECK(wr.ok);
  CHECK(rd.ok);
  CHECK(back == out);
  CHECK(wr.requests == bytes / burst);
  const double peak = cfg.dram.peak_gbps;
  INFO("burst " << burst << ": write " << wr.gbps() << " GB/s, read " << rd.gbps() << " GB/s, window "
                << dram.window_gbps() << " GB/s of " << peak);
  for (double g : {wr.gbps(), rd.gbps(), dram.window_gbps()}) {
    CHECK(g >= 0.9 * peak);
    CHECK(g <= peak);
  }
  CHECK(dram.window_utilization() <= 1.0);
  CHECK(dram.window_utilization() > 0.99);
  CHECK(dram.window_bytes() == bytes);
  CHECK(dram.bytes_total() == 2 * bytes);
  CHECK(dram.stats().reads == bytes / burst);
  CHECK(dram.stats().writes == bytes / burst);
  CHECK(dram.stats().bytes_read == bytes);
  CHECK(dram.stats().bytes_written == bytes);
}

}  // namespace

TEST_CASE("DRAM single access costs latency plus bus occupancy", "[dram]") {
  auto cfg = exact_cfg();
  rtgs::platform::sim_setup(cfg);
  const auto t0 = std::chrono::steady_clock::now();
  Dram dram("dram", cfg);  // 1 GiB by default: must be lazily backed
  const double construct_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(dram.size() == (uint64_t(1024) << 20));
  CHECK(construct_s < 0.5);
  MemProbe p("probe");
  p.socket.bind(dram.socket);
  p.body = [&](MemProbe& self) {
    // 64 B = 4 beats = 0.5 ns of bus time
    CHECK(self.read_latency(0x40, 64) == sc_time(80.5, SC_NS));
    CHECK(self.write_latency(0x1000, 64) == sc_time(80.5, SC_NS));
    // 4 B still occupies one 16-byte beat
    CHECK(self.read_latency(0x2000, 4) == sc_time(80.125, SC_NS));
    // 4 KiB burst: 32 ns on the bus
    CHECK(self.read_latency(0x3000, 4096) == sc_time(112, SC_NS));
    // two requests arriving together: the second waits for the bus
    const sc_time now = sc_time_stamp();
    std::vector<uint8_t> buf(128);
    sc_time d1 = SC_ZERO_TIME, d2 = SC_ZERO_TIME;
    REQUIRE(self.access(tlm::TLM_READ_COMMAND, 0, buf.data(), 64, d1) == tlm::TLM_OK_RESPONSE);
    REQUIRE(self.access(tlm::TLM_READ_COMMAND, 64, buf.data() + 64, 64, d2) == tlm::TLM_OK_RESPONSE);
    CHECK(d1 == sc_time(80.5, SC_NS));
    CHECK(d2 == sc_time(81, SC_NS));
    CHECK(dram.bus_free_at() == now + sc_time(1, SC_NS));
    // a request arriving later than bus_free starts at its arrival time
    sc_time d3(10, SC_NS);
    REQUIRE(self.access(tlm::TLM_READ_COMMAND, 0, buf.data(), 64, d3) == tlm::TLM_OK_RESPONSE);
    CHECK(d3 == sc_time(90.5, SC_NS));
    wait(d3);
  };
  sc_start();
  CHECK(p.ran);
  CHECK(dram.stats().reads == 6);
  CHECK(dram.stats().writes == 1);
  CHECK(dram.stats().busy == sc_time(0.5 * 5 + 0.125 + 32, SC_NS));
  CHECK(dram.occupancy(100) == sc_time(0.875, SC_NS));  // 7 beats
}

TEST_CASE("DRAM timing-only transactions are timed and counted but move no data", "[dram]") {
  auto cfg = exact_cfg();
  rtgs::platform::sim_setup(cfg);
  Dram dram("dram", cfg);
  MemProbe p("probe");
  p.socket.bind(dram.socket);
  p.body = [&](MemProbe& self) {
    std::vector<uint8_t> data(256), buf(256, 0xAB);
    std::iota(data.begin(), data.end(), uint8_t(1));
    sc_time d = SC_ZERO_TIME;
    REQUIRE(self.access(tlm::TLM_WRITE_COMMAND, 0x4000, data.data(), 256, d) == tlm::TLM_OK_RESPONSE);
    wait(d);
    auto timing_only = [&](tlm::tlm_command cmd, uint64_t addr) {
      tlm::tlm_generic_payload tx;
      rtgs::platform::setup_payload(tx, cmd, addr, buf.data(), 256);
      rtgs::platform::TimingOnlyExtension marker;
      tx.set_extension(&marker);
      sc_time delay = SC_ZERO_TIME;
      self.socket->b_transport(tx, delay);
      tx.clear_extension(&marker);
      CHECK(tx.get_response_status() == tlm::TLM_OK_RESPONSE);
      return delay;
    };
    // 256 B = 16 beats = 2 ns on the bus, as a normal access.
    CHECK(timing_only(tlm::TLM_READ_COMMAND, 0x4000) == sc_time(82, SC_NS));
    CHECK(buf == std::vector<uint8_t>(256, 0xAB));  // nothing read into the buffer
    wait(sc_time(82, SC_NS));
    CHECK(timing_only(tlm::TLM_WRITE_COMMAND, 0x4000) == sc_time(82, SC_NS));
    wait(sc_time(82, SC_NS));
    std::vector<uint8_t> back(256);
    d = SC_ZERO_TIME;
    REQUIRE(self.access(tlm::TLM_READ_COMMAND, 0x4000, back.data(), 256, d) == tlm::TLM_OK_RESPONSE);
    CHECK(back == data);  // the timing-only write left memory alone
  };
  sc_start();
  CHECK(p.ran);
  CHECK(dram.stats().reads == 2);
  CHECK(dram.stats().writes == 2);
  CHECK(dram.stats().bytes_read == 512);
  CHECK(dram.stats().bytes_written == 512);
}

TEST_CASE("DRAM streams 4 MiB in 256-byte bursts at 90-100% of peak", "[dram]") { check_stream(256, 64); }

TEST_CASE("DRAM streams 4 MiB in 4-KiB bursts at 90-100% of peak", "[dram]") { check_stream(4096, 8); }

TEST_CASE("DRAM row-buffer hits and misses", "[dram]") {
  auto cfg = exact_cfg();
  cfg.dram.row_model = true;
  cfg.dram.row_bytes = 2048;
  cfg.dram.banks = 16;
  rtgs::platform::sim_setup(cfg);
  Dram dram("dram", cfg);
  MemProbe p("probe");
  p.socket.bind(dram.socket);
  const sc_time miss(98.5, SC_NS), hit(80.5, SC_NS);
  p.body = [&](MemProbe& self) {
    CHECK(self.read_latency(0, 64) == miss);                // bank 0 closed
    CHECK(self.read_latency(64, 64) == hit);                // bank 0, row 0 open
    CHECK(self.write_latency(1024, 64) == hit);             // writes share the row buffer
    CHECK(self.read_latency(2048 * 16, 64) == miss);        // bank 0, row 1: conflict
    CHECK(self.read_latency(128, 64) == miss);              // row 0 was closed by it
    CHECK(self.read_latency(2048, 64) == miss);             // bank 1 first use
    CHECK(self.read_latency(2048 + 512, 64) == hit);        // bank 1 row 0
    // 4 KiB over banks 2 and 3, both closed: one row-miss penalty, 32 ns on the bus
    CHECK(self.read_latency(4096, 4096) == sc_time(80 + 18 + 32, SC_NS));
    CHECK(self.read_latency(4096 + 2048 + 64, 64) == hit);  // bank 3 row 0 now open
  };
  sc_start();
  CHECK(p.ran);
  CHECK(dram.stats().row_hits == 4);
  CHECK(dram.stats().row_misses == 6);
}

TEST_CASE("DRAM error responses", "[dram]") {
  auto cfg = exact_cfg();
  cfg.dram.size_mb = 1;
  rtgs::platform::sim_setup(cfg);
  Dram dram("dram", cfg);
  MemProbe p("probe");
  p.socket.bind(dram.socket);
  p.body = [&](MemProbe& self) {
    std::vector<uint8_t> buf(64);
    unsigned char be[64];
    std::memset(be, 0xff, sizeof be);
    sc_time d = SC_ZERO_TIME;
    const uint64_t end = 1 << 20;
    CHECK(self.access(tlm::TLM_READ_COMMAND, end, buf.data(), 4, d) == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    CHECK(self.access(tlm::TLM_WRITE_COMMAND, end - 2, buf.data(), 4, d) == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    CHECK(self.access(tlm::TLM_READ_COMMAND, 0, buf.data(), 0, d) == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    CHECK(self.access(tlm::TLM_WRITE_COMMAND, 0, buf.data(), 16, d, be) == tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
    CHECK(self.access(tlm::TLM_READ_COMMAND, 0, buf.data(), 16, d, nullptr, 4) == tlm::TLM_BURST_ERROR_RESPONSE);
    CHECK(self.access(tlm::TLM_IGNORE_COMMAND, 0, buf.data(), 4, d) == tlm::TLM_COMMAND_ERROR_RESPONSE);
    CHECK(d == SC_ZERO_TIME);  // errors cost no time
    CHECK(self.access(tlm::TLM_READ_COMMAND, end - 4, buf.data(), 4, d) == tlm::TLM_OK_RESPONSE);
  };
  sc_start();
  CHECK(p.ran);
  CHECK(dram.stats().errors == 6);
  CHECK(dram.stats().reads == 1);
  CHECK(dram.stats().writes == 0);
  CHECK(dram.bytes_total() == 4);
}

TEST_CASE("DRAM injected errors withdraw DMI until cleared", "[dram]") {
  auto cfg = exact_cfg();
  cfg.dram.size_mb = 1;
  rtgs::platform::sim_setup(cfg);
  Dram dram("dram", cfg);
  MemProbe p("probe");
  p.socket.bind(dram.socket);
  p.body = [&](MemProbe& self) {
    std::vector<uint8_t> buf(64);
    tlm::tlm_generic_payload q;
    tlm::tlm_dmi dmi;
    REQUIRE(self.socket->get_direct_mem_ptr(q, dmi));
    dram.inject_error(0x1000, 0x1fff, tlm::TLM_GENERIC_ERROR_RESPONSE);
    CHECK(self.invalidations == 1);
    tlm::tlm_dmi dmi2;
    CHECK_FALSE(self.socket->get_direct_mem_ptr(q, dmi2));
    sc_time d = SC_ZERO_TIME;
    CHECK(self.access(tlm::TLM_READ_COMMAND, 0x1800, buf.data(), 16, d) == tlm::TLM_GENERIC_ERROR_RESPONSE);
    CHECK(self.access(tlm::TLM_WRITE_COMMAND, 0xff0, buf.data(), 32, d) == tlm::TLM_GENERIC_ERROR_RESPONSE);
    CHECK(self.access(tlm::TLM_READ_COMMAND, 0x1ff8, buf.data(), 16, d) == tlm::TLM_GENERIC_ERROR_RESPONSE);
    CHECK(d == SC_ZERO_TIME);
    CHECK(self.access(tlm::TLM_READ_COMMAND, 0xfe0, buf.data(), 32, d) == tlm::TLM_OK_RESPONSE);
    CHECK(self.access(tlm::TLM_READ_COMMAND, 0x2000, buf.data(), 32, d) == tlm::TLM_OK_RESPONSE);
    CHECK_FALSE(self.last_dmi_hint);
    dram.inject_error(0x3000, 0x3000, tlm::TLM_ADDRESS_ERROR_RESPONSE);
    CHECK(self.invalidations == 1);  // no pointer outstanding: nothing to invalidate
    CHECK(self.access(tlm::TLM_READ_COMMAND, 0x2ffc, buf.data(), 8, d) == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    dram.clear_errors();
    CHECK(self.access(tlm::TLM_READ_COMMAND, 0x1800, buf.data(), 16, d) == tlm::TLM_OK_RESPONSE);
    CHECK(self.last_dmi_hint);
    tlm::tlm_dmi dmi3;
    CHECK(self.socket->get_direct_mem_ptr(q, dmi3));
    wait(d);
  };
  sc_start();
  CHECK(p.ran);
  CHECK(dram.stats().errors == 4);
  CHECK(dram.stats().dmi_grants == 2);
  CHECK(dram.stats().dmi_refusals == 1);
}

TEST_CASE("DRAM DMI, debug transport and per-initiator statistics", "[dram]") {
  auto cfg = exact_cfg();
  cfg.dram.size_mb = 4;
  rtgs::platform::sim_setup(cfg);
  Dram dram("dram", cfg);
  Dram closed("closed", cfg, /*allow_dmi=*/false);
  auto cfg_off = cfg;
  cfg_off.sim.dmi = false;
  Dram off("off", cfg_off);
  MemProbe a("a", rtgs::platform::kInitRtgs), b("b", rtgs::platform::kInitSm), c("c");
  a.socket.bind(dram.socket);
  b.socket.bind(closed.socket);
  c.socket.bind(off.socket);
  a.body = [&](MemProbe& self) {
    uint32_t w = 0x12345678, r = 0;
    sc_time d = SC_ZERO_TIME;
    REQUIRE(self.access(tlm::TLM_WRITE_COMMAND, 0x100, &w, 4, d) == tlm::TLM_OK_RESPONSE);
    CHECK(self.last_dmi_hint);
    tlm::tlm_generic_payload q;
    tlm::tlm_dmi dmi;
    REQUIRE(self.socket->get_direct_mem_ptr(q, dmi));
    CHECK(dmi.get_start_address() == 0);
    CHECK(dmi.get_end_address() == dram.size() - 1);
    CHECK(dmi.is_read_write_allowed());
    CHECK(dmi.get_read_latency() == sc_time(80, SC_NS));
    CHECK(dmi.get_dmi_ptr() == dram.data());
    std::memcpy(&r, dmi.get_dmi_ptr() + 0x100, 4);
    CHECK(r == w);
    // debug transport: functional, no timing, no statistics
    uint32_t dbg = 0xcafef00d;
    tlm::tlm_generic_payload t;
    rtgs::platform::setup_payload(t, tlm::TLM_WRITE_COMMAND, 0x200, &dbg, 4);
    CHECK(self.socket->transport_dbg(t) == 4);
    uint32_t back = 0;
    rtgs::platform::setup_payload(t, tlm::TLM_READ_COMMAND, 0x200, &back, 4);
    CHECK(self.socket->transport_dbg(t) == 4);
    CHECK(back == dbg);
    rtgs::platform::setup_payload(t, tlm::TLM_READ_COMMAND, dram.size() - 2, &back, 4);
    CHECK(self.socket->transport_dbg(t) == 2);  // clipped at the end
    REQUIRE(self.access(tlm::TLM_READ_COMMAND, 0x200, &r, 4, d) == tlm::TLM_OK_RESPONSE);
    CHECK(r == dbg);
    wait(d);
  };
  b.body = [&](MemProbe& self) {
    tlm::tlm_generic_payload q;
    tlm::tlm_dmi dmi;
    CHECK_FALSE(self.socket->get_direct_mem_ptr(q, dmi));
    std::vector<uint8_t> buf(256);
    sc_time d = SC_ZERO_TIME;
    REQUIRE(self.access(tlm::TLM_READ_COMMAND, 0, buf.data(), 256, d) == tlm::TLM_OK_RESPONSE);
    CHECK_FALSE(self.last_dmi_hint);
    closed.set_allow_dmi(true);
    CHECK(self.socket->get_direct_mem_ptr(q, dmi));
    closed.set_allow_dmi(false);
    CHECK(self.invalidations == 1);
    wait(d);
  };
  c.body = [&](MemProbe& self) {
    tlm::tlm_generic_payload q;
    tlm::tlm_dmi dmi;
    CHECK_FALSE(self.socket->get_direct_mem_ptr(q, dmi));
  };
  sc_start();
  CHECK((a.ran && b.ran && c.ran));
  using rtgs::platform::kInitRtgs;
  using rtgs::platform::kInitSm;
  CHECK(dram.stats().debug_accesses == 3);
  CHECK(dram.stats().initiator(kInitRtgs).writes == 1);
  CHECK(dram.stats().initiator(kInitRtgs).reads == 1);
  CHECK(dram.stats().initiator(kInitRtgs).bytes_read == 4);
  CHECK(dram.stats().initiator(kInitSm).reads == 0);
  CHECK(closed.stats().initiator(kInitSm).bytes_read == 256);
  CHECK(closed.stats().initiator(rtgs::platform::kNoInitiator).reads == 0);
  CHECK(closed.stats().dmi_refusals == 1);
  CHECK(off.stats().dmi_refusals == 1);
}

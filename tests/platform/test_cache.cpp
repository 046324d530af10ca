// Cache model tests: hit/miss latency, write-back eviction, LRU, per-initiator statistics,
// DMI forwarding, error propagation, burst fills at DRAM bandwidth, flush and invalidate.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <systemc>
#include <tlm>

#include "mem_probe.hpp"
#include "rtgs/common/config.hpp"
#include "rtgs/platform/bus_master.hpp"
#include "rtgs/platform/cache.hpp"
#include "rtgs/platform/dram.hpp"
#include "rtgs/platform/memory.hpp"
#include "rtgs/platform/sim.hpp"

using namespace sc_core;
using rtgs::platform::Cache;
using rtgs::platform::Dram;
using rtgs_test::MemProbe;

namespace {

// 128 GB/s = 128 B/ns, 80 ns DRAM latency: a 128-byte line fill is 80 + 1 ns.
rtgs::Config exact_cfg() {
  rtgs::Config cfg;
  cfg.sim.memory_sample = 1;  // exact line counts (every line simulated)
  cfg.dram.model = "simple";  // plain bus: latency + occupancy, hand-derivable
  cfg.dram.peak_gbps = 128.0;
  cfg.dram.bus_bits = 128;
  cfg.dram.latency_ns = 80.0;
  cfg.dram.size_mb = 64;
  return cfg;
}

// 2 MiB, 128-byte lines, 16 ways, 40 ns hit (20 cycles at 500 MHz), 2 ns per further line.
struct L2System {
  Dram dram;
  Cache l2;
  MemProbe probe;
  explicit L2System(const rtgs::Config& cfg, bool allow_dmi = false, int id = rtgs::platform::kNoInitiator)
      : dram("dram", cfg), l2("l2", 2 << 20, 128, 16, sc_time(40, SC_NS), allow_dmi, sc_time(2, SC_NS)),
        probe("probe", id) {
    probe.socket.bind(l2.socket);
    l2.mem.bind(dram.socket);
  }
};

// 4 KiB, 64-byte lines, 4 ways = 16 sets: addresses k * 1024 share set 0.
struct SmallSystem {
  Dram dram;
  Cache c;
  MemProbe probe;
  explicit SmallSystem(const rtgs::Config& cfg)
      : dram("dram", cfg), c("c", 4096, 64, 4, sc_time(10, SC_NS), false, sc_time(1, SC_NS)), probe("probe") {
    probe.socket.bind(c.socket);
    c.mem.bind(dram.socket);
  }
};

}  // namespace

TEST_CASE("L2 hit latency and miss-to-DRAM latency are exact", "[cache]") {
  auto cfg = exact_cfg();
  rtgs::platform::sim_setup(cfg);
  L2System s(cfg);
  s.probe.body = [&](MemProbe& p) {
    // read miss, one line: hit path 40 + DRAM latency 80 + occupancy of 128 B (1 ns)
    CHECK(p.read_latency(0, 64) == sc_time(121, SC_NS));
    CHECK(p.read_latency(0, 64) == sc_time(40, SC_NS));
    CHECK(p.read_latency(64, 64) == sc_time(40, SC_NS));  // same line
    // 4 missing lines: one 512-byte burst, 40 + 80 + 4
    CHECK(p.read_latency(0x1000, 512) == sc_time(124, SC_NS));
    CHECK(s.dram.stats().reads == 2);
    CHECK(s.dram.stats().bytes_read == 128 + 512);
    // 4 hits: hit latency + 3 line intervals
    CHECK(p.read_latency(0x1000, 512) == sc_time(46, SC_NS));
    // 4 hits then 2 misses: fill of 256 B (40 + 80 + 2) dominates the hit path (40 + 5 * 2)
    CHECK(p.read_latency(0x1000, 768) == sc_time(122, SC_NS));
    CHECK(s.dram.stats().reads == 3);
    // unaligned 128 B touches two lines: one 256-byte burst
    CHECK(p.read_latency(0x2040, 128) == sc_time(122, SC_NS));
    // partial-line write miss fetches the line; full-line write miss does not
    CHECK(p.write_latency(0x3000, 64) == sc_time(121, SC_NS));
    CHECK(p.write_latency(0x4000, 128) == sc_time(40, SC_NS));
    CHECK(s.dram.stats().reads == 5);
    CHECK(s.dram.stats().writes == 0);
    CHECK(s.l2.is_dirty(0x3000));
    CHECK(s.l2.is_dirty(0x4000));
    CHECK_FALSE(s.l2.is_dirty(0x1000));
  };
  sc_start();
  REQUIRE(s.probe.ran);
  const auto& t = s.l2.stats().total;
  CHECK(t.accesses == 9);
  CHECK(t.line_hits == 1 + 1 + 4 + 4);
  CHECK(t.line_misses == 1 + 4 + 2 + 2 + 1 + 1);
  CHECK(t.evictions == 0);
  CHECK(s.l2.stats().fill_bursts == 5);
  CHECK(s.l2.hit_counter() == t.line_hits);
  CHECK(s.l2.miss_counter() == t.line_misses);
}

TEST_CASE("Cache eviction writes dirty victims back", "[cache]") {
  auto cfg = exact_cfg();
  rtgs::platform::sim_setup(cfg);
  SmallSystem s(cfg);
  std::vector<uint8_t> pattern(64);
  s.probe.body = [&](MemProbe& p) {
    sc_time d = SC_ZERO_TIME;
    // four dirty full lines fill set 0 without any DRAM traffic
    for (uint64_t k = 0; k < 4; ++k) {
      for (unsigned i = 0; i < 64; ++i) pattern[i] = uint8_t(k * 64 + i);
      d = SC_ZERO_TIME;
      REQUIRE(p.access(tlm::TLM_WRITE_COMMAND, k * 1024, pattern.data(), 64, d) == tlm::TLM_OK_RESPONSE);
      CHECK(d == sc_time(10, SC_NS));
      wait(d);
    }
    CHECK(s.dram.stats().reads + s.dram.stats().writes == 0);
    CHECK(s.dram.data()[1024 + 5] == uint8_t(64 + 5));  // data went down functionally
    // a fifth line evicts the LRU one (0): one 64-byte write-back, not on the request's path
    CHECK(p.write_latency(4 * 1024, 64) == sc_time(10, SC_NS));
    CHECK(s.dram.stats().writes == 1);
    CHECK(s.dram.stats().bytes_written == 64);
    CHECK_FALSE(s.c.contains(0));
    CHECK(p.write_latency(5 * 1024, 64) == sc_time(10, SC_NS));  // evicts 1024
    CHECK(s.dram.stats().writes == 2);
    // a read miss evicting a dirty line: fill first (10 + 80 + 0.5), write-back behind it
    CHECK(p.read_latency(6 * 1024, 64) == sc_time(90.5, SC_NS));
    CHECK(s.dram.stats().writes == 3);
    CHECK(s.dram.stats().reads == 1);
  };
  sc_start();
  REQUIRE(s.probe.ran);
  const auto& t = s.c.stats().total;
  CHECK(t.evictions == 3);
  CHECK(t.writebacks == 3);
  CHECK(s.c.stats().writeback_bytes == 3 * 64);
  CHECK(s.dram.stats().bytes_written == 3 * 64);
  // write-backs carried memory's own contents: nothing was clobbered
  for (uint64_t k = 0; k < 4; ++k) CHECK(s.dram.data()[k * 1024 + 7] == uint8_t(k * 64 + 7));
}

TEST_CASE("Cache replacement is least-recently-used", "[cache]") {
  auto cfg = exact_cfg();
  rtgs::platform::sim_setup(cfg);
  SmallSystem s(cfg);
  s.probe.body = [&](MemProbe& p) {
    for (uint64_t k = 0; k < 4; ++k) p.read_latency(k * 1024, 4);
    CHECK(p.read_latency(0, 4) == sc_time(10, SC_NS));  // touch 0: 1024 is now LRU
    p.read_latency(4 * 1024, 4);                         // evicts 1024
    CHECK(s.c.contains(0));
    CHECK_FALSE(s.c.contains(1024));
    CHECK(s.c.contains(2048));
    CHECK(s.c.contains(3072));
    CHECK(s.c.contains(4096));
    p.read_latency(1024, 4);  // evicts 2048 (oldest now)
    CHECK_FALSE(s.c.contains(2048));
    CHECK(s.c.contains(0));
    CHECK(p.read_latency(0, 4) == sc_time(10, SC_NS));
    // other sets are independent
    CHECK(p.read_latency(64, 4) == sc_time(90.5, SC_NS));
    CHECK(s.c.contains(0));
  };
  sc_start();
  REQUIRE(s.probe.ran);
  CHECK(s.c.stats().total.evictions == 2);
  CHECK(s.c.stats().total.writebacks == 0);
  CHECK(s.c.stats().total.line_hits == 2);
  CHECK(s.c.stats().total.line_misses == 7);
  CHECK(s.dram.stats().writes == 0);
}

TEST_CASE("Cache streaming walk of large requests equals the per-line walk", "[cache]") {
  // Random reads and writes (partial and whole lines, some covering the cache many times over)
  // on pairs of caches that differ only in the streaming shortcut: every request's delay and
  // status, the tag state after it (resident and dirty per line), the statistics and the DRAM
  // traffic must match, and so must a final flush.
  auto cfg = exact_cfg();
  rtgs::platform::sim_setup(cfg);
  struct Geometry {
    uint64_t size;
    unsigned line, ways;
  };
  const Geometry geos[] = {{4096, 64, 4}, {8192, 64, 8}, {4096, 128, 16}, {2048, 64, 1}};
  struct Pair {
    std::unique_ptr<Dram> dram[2];
    std::unique_ptr<Cache> cache[2];
    std::unique_ptr<MemProbe> probe[2];
    std::vector<std::string> trace[2];
  };
  std::vector<std::unique_ptr<Pair>> pairs;
  unsigned g = 0;
  for (const Geometry& geo : geos) {
    auto pr = std::make_unique<Pair>();
    for (int k = 0; k < 2; ++k) {
      const std::string tag = std::to_string(g) + (k ? "f" : "s");
      pr->dram[k] = std::make_unique<Dram>(("dram" + tag).c_str(), cfg);
      pr->cache[k] = std::make_unique<Cache>(("c" + tag).c_str(), geo.size, geo.line, geo.ways, sc_time(10, SC_NS),
                                             false, sc_time(1, SC_NS));
      pr->cache[k]->set_streaming_walk(k == 1);
      pr->probe[k] = std::make_unique<MemProbe>(("p" + tag).c_str());
      pr->probe[k]->socket.bind(pr->cache[k]->socket);
      pr->cache[k]->mem.bind(pr->dram[k]->socket);
      Pair* raw = pr.get();
      Cache* c = pr->cache[k].get();
      const uint64_t span = geo.size * 4;  // addresses: four cache sizes
      const unsigned line = geo.line;
      pr->probe[k]->body = [raw, k, c, span, line, seed = 17 + g](MemProbe& p) {
        std::mt19937_64 rng(seed);
        std::vector<uint8_t> buf(span * 3);
        auto& out = raw->trace[k];
        for (int i = 0; i < 400; ++i) {
          const bool write = rng() % 2 == 0;
          uint64_t addr = rng() % span;
          uint64_t len = 0;
          switch (rng() % 4) {
            case 0: len = 1 + rng() % (2 * line); break;           // a line or two
            case 1: len = 1 + rng() % (span / 2); break;           // up to two cache sizes
            case 2: len = c->size_bytes() + rng() % (2 * span); break;  // always streaming
            default: addr -= addr % line; len = line * (1 + rng() % (span / line)); break;  // whole lines
          }
          sc_time d = SC_ZERO_TIME;
          const auto st = p.access(write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND, addr, buf.data(),
                                   unsigned(len), d);
          std::string state = std::to_string(int(st)) + " " + d.to_string() + " ";
          for (uint64_t a = 0; a < span * 3; a += line)
            state += c->contains(a) ? (c->is_dirty(a) ? 'D' : 'v') : '.';
          out.push_back(state);
          if (rng() % 3 == 0) wait(d);
        }
        sc_time f = SC_ZERO_TIME;
        out.push_back("flush " + std::to_string(int(c->flush(f))) + " " + f.to_string());
      };
    }
    pairs.push_back(std::move(pr));
    ++g;
  }
  sc_start();
  for (size_t i = 0; i < pairs.size(); ++i) {
    INFO("geometry " << i);
    const Pair& pr = *pairs[i];
    REQUIRE(pr.probe[0]->ran);
    REQUIRE(pr.probe[1]->ran);
    REQUIRE(pr.trace[0].size() == pr.trace[1].size());
    for (size_t r = 0; r < pr.trace[0].size(); ++r) {
      INFO("request " << r);
      REQUIRE(pr.trace[0][r] == pr.trace[1][r]);
    }
    const auto &a = pr.cache[0]->stats(), &b = pr.cache[1]->stats();
    CHECK(a.total.line_hits == b.total.line_hits);
    CHECK(a.total.line_misses == b.total.line_misses);
    CHECK(a.total.evictions == b.total.evictions);
    CHECK(a.total.writebacks == b.total.writebacks);
    CHECK(a.fill_bursts == b.fill_bursts);
    CHECK(a.fill_bytes == b.fill_bytes);
    CHECK(a.writeback_bursts == b.writeback_bursts);
    CHECK(a.writeback_bytes == b.writeback_bytes);
    CHECK(a.total.line_hits > 0);
    CHECK(a.total.evictions > 0);
    const auto &da = pr.dram[0]->stats(), &db = pr.dram[1]->stats();
    CHECK(da.reads == db.reads);
    CHECK(da.writes == db.writes);
    CHECK(da.bytes_read == db.bytes_read);
    CHECK(da.bytes_written == db.bytes_written);
    CHECK(da.busy == db.busy);
  }
}

TEST_CASE("Cache statistics per initiator", "[cache]") {
  auto cfg = exact_cfg();
  rtgs::platform::sim_setup(cfg);
  using rtgs::platform::kInitRtgs;
  using rtgs::platform::kInitSm;
  Dram dram("dram", cfg);
  Cache l2("l2", 2 << 20, 128, 16, sc_time(40, SC_NS), false, sc_time(2, SC_NS));
  MemProbe sm("sm", kInitSm), rt("rtgs", kInitRtgs);
  sm.socket.bind(l2.socket);
  rt.socket.bind(l2.socket);
  l2.mem.bind(dram.socket);
  std::vector<uint8_t> buf(1024);
  sm.body = [&](MemProbe& p) {
    CHECK(p.read_latency(0, 1024) == sc_time(40 + 80 + 8, SC_NS));  // 8 lines in one burst
    p.write_latency(0x10000, 100);                                  // 1 partial line: fill
  };
  rt.body = [&](MemProbe& p) {
    wait(1, SC_US);
    CHECK(p.read_latency(0, 512) == sc_time(40 + 3 * 2, SC_NS));  // the SM's lines
    p.read_latency(0x20000, 256);
  };
  sc_start();
  REQUIRE((sm.ran && rt.ran));
  const auto& a = l2.stats().initiator(kInitSm);
  const auto& b = l2.stats().initiator(kInitRtgs);
  CHECK(a.accesses == 2);
  CHECK(a.line_misses == 9);
  CHECK(a.line_hits == 0);
  CHECK(a.bytes_read == 1024);
  CHECK(a.bytes_written == 100);
  CHECK(b.accesses == 2);
  CHECK(b.line_hits == 4);
  CHECK(b.line_misses == 2);
  CHECK(b.hit_rate() == Approx(4.0 / 6.0));
  CHECK(l2.stats().initiator(rtgs::platform::kInitHost).accesses == 0);
  CHECK(l2.stats().total.accesses == 4);
  CHECK(l2.stats().total.line_hits == 4);
  CHECK(l2.stats().total.line_misses == 11);
  // the fills carried the requester's id downstream
  CHECK(dram.stats().initiator(kInitSm).bytes_read == 1024 + 128);
  CHECK(dram.stats().initiator(kInitRtgs).bytes_read == 256);
  CHECK(dram.stats().initiator(rtgs::platform::kNoInitiator).reads == 0);
}

TEST_CASE("Cache forwards DMI only when allowed", "[cache]") {
  auto cfg = exact_cfg();
  rtgs::platform::sim_setup(cfg);
  Dram dram("dram", cfg);
  Cache open("open", 64 << 10, 128, 4, sc_time(40, SC_NS), /*allow_dmi=*/true);
  Cache shut("shut", 64 << 10, 128, 4, sc_time(40, SC_NS), /*allow_dmi=*/false);
  MemProbe a("a"), b("b");
  a.socket.bind(open.socket);
  b.socket.bind(shut.socket);
  open.mem.bind(dram.socket);
  shut.mem.bind(dram.socket);
  a.body = [&](MemProbe& p) {
    uint32_t w = 0xabcd1234;
    sc_time d = SC_ZERO_TIME;
    REQUIRE(p.access(tlm::TLM_WRITE_COMMAND, 0x80, &w, 4, d) == tlm::TLM_OK_RESPONSE);
    CHECK(p.last_dmi_hint);
    tlm::tlm_generic_payload q;
    q.set_address(0x80);
    tlm::tlm_dmi dmi;
    REQUIRE(p.socket->get_direct_mem_ptr(q, dmi));
    CHECK(dmi.get_dmi_ptr() == dram.data());
    uint32_t r = 0;
    std::memcpy(&r, dmi.get_dmi_ptr() + 0x80, 4);
    CHECK(r == w);
    wait(d);
    wait(1, SC_US);
    CHECK(p.invalidations == 1);  // the DRAM fault below was forwarded up
    open.set_allow_dmi(false);
    tlm::tlm_dmi dmi2;
    CHECK_FALSE(p.socket->get_direct_mem_ptr(q, dmi2));
  };
  b.body = [&](MemProbe& p) {
    wait(100, SC_NS);
    tlm::tlm_generic_payload q;
    tlm::tlm_dmi dmi;
    CHECK_FALSE(p.socket->get_direct_mem_ptr(q, dmi));
    uint32_t r = 0;
    sc_time d = SC_ZERO_TIME;
    REQUIRE(p.access(tlm::TLM_READ_COMMAND, 0x80, &r, 4, d) == tlm::TLM_OK_RESPONSE);
    CHECK(r == 0xabcd1234);  // the refusing cache still moves data (via the DRAM's DMI)
    CHECK_FALSE(p.last_dmi_hint);
    wait(d);
    dram.inject_error(0xf000, 0xffff, tlm::TLM_GENERIC_ERROR_RESPONSE);
    // DRAM DMI withdrawn: the data path falls back to debug transport
    REQUIRE(p.access(tlm::TLM_READ_COMMAND, 0x84, &r, 4, d) == tlm::TLM_OK_RESPONSE);
    CHECK(b.invalidations == 0);  // shut never handed out a pointer
  };
  sc_start();
  REQUIRE((a.ran && b.ran));
  CHECK(open.stats().dmi_grants == 1);
  CHECK(open.stats().dmi_refusals == 1);
  CHECK(shut.stats().dmi_refusals == 1);
  CHECK(shut.stats().functional_dmi == 1);
  CHECK(shut.stats().functional_dbg == 1);
  CHECK(open.stats().functional_dmi == 1);
}

TEST_CASE("Downstream errors surface upstream unchanged", "[cache]") {
  auto cfg = exact_cfg();
  cfg.dram.size_mb = 1;
  rtgs::platform::sim_setup(cfg);
  L2System s(cfg);
  s.dram.inject_error(0x8000, 0x8fff, tlm::TLM_GENERIC_ERROR_RESPONSE);
  s.probe.body = [&](MemProbe& p) {
    std::vector<uint8_t> buf(256);
    unsigned char be[16];
    std::memset(be, 0xff, sizeof be);
    sc_time d = SC_ZERO_TIME;
    CHECK(p.access(tlm::TLM_READ_COMMAND, 0x8000, buf.data(), 64, d) == tlm::TLM_GENERIC_ERROR_RESPONSE);
    CHECK_FALSE(s.l2.contains(0x8000));
    // a run straddling into the faulty range fails as a whole
    CHECK(p.access(tlm::TLM_READ_COMMAND, 0x7f80, buf.data(), 256, d) == tlm::TLM_GENERIC_ERROR_RESPONSE);
    CHECK_FALSE(s.l2.contains(0x7f80));
    // beyond the DRAM: read miss fill fails; a full-line write (no fill) fails functionally
    CHECK(p.access(tlm::TLM_READ_COMMAND, 1 << 20, buf.data(), 64, d) == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    CHECK(p.access(tlm::TLM_WRITE_COMMAND, 1 << 20, buf.data(), 128, d) == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    CHECK_FALSE(s.l2.contains(1 << 20));
    // what the cache cannot walk goes downstream as is
    CHECK(p.access(tlm::TLM_WRITE_COMMAND, 0, buf.data(), 16, d, be) == tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
    CHECK(p.access(tlm::TLM_IGNORE_COMMAND, 0, buf.data(), 16, d) == tlm::TLM_COMMAND_ERROR_RESPONSE);
    CHECK(p.access(tlm::TLM_READ_COMMAND, 0, buf.data(), 16, d, nullptr, 8) == tlm::TLM_BURST_ERROR_RESPONSE);
    CHECK(p.access(tlm::TLM_READ_COMMAND, 0x9000, buf.data(), 64, d) == tlm::TLM_OK_RESPONSE);
    wait(d);
  };
  sc_start();
  REQUIRE(s.probe.ran);
  CHECK(s.l2.stats().errors == 7);
  CHECK(s.l2.stats().bypass == 3);
  CHECK(s.dram.stats().errors == 2 + 1 + 3);
}

TEST_CASE("L2 read misses stream at DRAM bandwidth", "[cache]") {
  rtgs::Config cfg;  // 104 GB/s, 80 ns
  cfg.sim.memory_sample = 1;  // exact line counts (every line simulated)
  cfg.dram.size_mb = 64;
  rtgs::platform::sim_setup(cfg);
  Dram dram("dram", cfg);
  Cache l2("l2", Cache::l2_params(cfg));
  MemProbe p("dma", rtgs::platform::kInitRtgs);
  p.socket.bind(l2.socket);
  l2.mem.bind(dram.socket);
  const uint64_t bytes = 4 << 20;
  for (uint64_t i = 0; i < bytes; ++i) dram.data()[0x400000 + i] = uint8_t(i * 7 + 3);
  std::vector<uint8_t> back(bytes);
  rtgs_test::StreamResult r;
  p.body = [&](MemProbe& self) { r = self.stream(tlm::TLM_READ_COMMAND, 0x400000, back, 4096, 8); };
  sc_start();
  REQUIRE(p.ran);
  CHECK(r.ok);
  CHECK(std::memcmp(back.data(), dram.data() + 0x400000, bytes) == 0);
  INFO("through L2: " << r.gbps() << " GB/s, DRAM window " << dram.window_gbps() << " GB/s");
  CHECK(r.gbps() >= 0.9 * cfg.dram.peak_gbps);
  CHECK(r.gbps() <= cfg.dram.peak_gbps);
  CHECK(dram.window_gbps() >= 0.9 * cfg.dram.peak_gbps);
  CHECK(dram.stats().reads == bytes / 4096);  // one fill burst per request
  CHECK(l2.stats().total.line_misses == bytes / 128);
  CHECK(l2.stats().total.evictions == (bytes - (2 << 20)) / 128);
}

TEST_CASE("Cache flush writes contiguous dirty lines in one burst and invalidate drops all", "[cache]") {
  auto cfg = exact_cfg();
  rtgs::platform::sim_setup(cfg);
  SmallSystem s(cfg);
  s.probe.body = [&](MemProbe& p) {
    std::vector<uint8_t> buf(512, 0x5a);
    sc_time d = SC_ZERO_TIME;
    REQUIRE(p.access(tlm::TLM_WRITE_COMMAND, 0x2000, buf.data(), 512, d) == tlm::TLM_OK_RESPONSE);
    REQUIRE(p.access(tlm::TLM_WRITE_COMMAND, 0x3000, buf.data(), 64, d) == tlm::TLM_OK_RESPONSE);
    wait(d);
    CHECK(s.dram.stats().writes == 0);
    sc_time f = SC_ZERO_TIME;
    CHECK(s.c.flush(f) == tlm::TLM_OK_RESPONSE);
    CHECK(f == sc_time(80 + 4 + 0.5, SC_NS));  // 512 B then 64 B queued on the bus
    CHECK(s.dram.stats().writes == 2);
    CHECK(s.dram.stats().bytes_written == 576);
    CHECK(s.c.contains(0x2000));
    CHECK_FALSE(s.c.is_dirty(0x2000));
    sc_time f2 = SC_ZERO_TIME;
    s.c.flush(f2);
    CHECK(f2 == SC_ZERO_TIME);  // nothing dirty any more
    wait(f);
    s.c.invalidate();
    CHECK_FALSE(s.c.contains(0x2000));
    CHECK(p.read_latency(0x2000, 64) == sc_time(90.5, SC_NS));
  };
  sc_start();
  REQUIRE(s.probe.ran);
  CHECK(s.c.stats().writeback_bursts == 2);
  CHECK(s.c.stats().total.writebacks == 9);
  CHECK(s.c.stats().initiator(rtgs::platform::kNoInitiator).writebacks == 9);
}

TEST_CASE("Gaussian Sharing Cache in front of the L2 from the configuration", "[cache]") {
  auto cfg = exact_cfg();
  rtgs::platform::sim_setup(cfg);
  Dram dram("dram", cfg);
  Cache l2("l2", Cache::l2_params(cfg));
  Cache gc("gcache", Cache::gcache_params(cfg));
  MemProbe p("re", rtgs::platform::kInitRtgs);
  p.socket.bind(gc.socket);
  gc.mem.bind(l2.socket);
  l2.mem.bind(dram.socket);
  CHECK(gc.sets() == 160);  // 80 KiB / (64 B x 8 ways): not a power of two
  CHECK(gc.hit_latency() == sc_time(4, SC_NS));
  CHECK(l2.hit_latency() == sc_time(40, SC_NS));
  CHECK(l2.line_interval() == sc_time(2, SC_NS));
  p.body = [&](MemProbe& self) {
    CHECK(self.read_latency(0, 64) == sc_time(4 + 40 + 80 + 1, SC_NS));  // misses everywhere
    CHECK(self.read_latency(0, 64) == sc_time(4, SC_NS));               // gcache hit
    CHECK(self.read_latency(64, 64) == sc_time(4 + 40, SC_NS));         // gcache miss, L2 hit
    CHECK(self.read_latency(160 * 64, 64) == sc_time(125, SC_NS));      // set 0 again, new L2 line
    CHECK(self.read_latency(0, 64) == sc_time(4, SC_NS));
  };
  sc_start();
  REQUIRE(p.ran);
  CHECK(gc.stats().initiator(rtgs::platform::kInitRtgs).line_hits == 2);
  CHECK(l2.stats().initiator(rtgs::platform::kInitRtgs).line_misses == 2);
  CHECK(l2.stats().initiator(rtgs::platform::kInitRtgs).line_hits == 1);
  CHECK(dram.stats().initiator(rtgs::platform::kInitRtgs).bytes_read == 256);
}

namespace {
// A BusMaster in front of a 64 KiB cache and DRAM, running `script` from its thread.
struct DirectSystem : sc_module {
  Dram dram;
  Cache c;
  rtgs::platform::BusMaster bus;
  std::function<void(DirectSystem&)> script;
  bool ran = false;
  DirectSystem(sc_module_name n, const rtgs::Config& cfg, bool allow_dmi)
      : sc_module(n), dram("dram", cfg), c("c", 64 << 10, 128, 4, sc_time(40, SC_NS), allow_dmi, sc_time(2, SC_NS)),
        bus(std::string(n) + ".bus", rtgs::platform::kInitRtgs) {
    bus.socket.bind(c.socket);
    c.mem.bind(dram.socket);
    bus.set_auto_sync(false);
    SC_THREAD(run);
  }
  void run() {
    script(*this);
    ran = true;
  }
};
}  // namespace

TEST_CASE("BusMaster read_direct/write_direct: same data, timing and traffic as read/write, with or without DMI",
          "[cache]") {
  auto cfg = exact_cfg();
  rtgs::platform::sim_setup(cfg);
  struct Log {
    std::vector<sc_time> t;
    bool data_ok = true, error_thrown = false;
  };
  auto script = [](bool direct, Log& log) {
    return [direct, &log](DirectSystem& s) {
      auto& bus = s.bus;
      std::vector<uint8_t> a(64 << 10), b(40000), got;
      for (size_t i = 0; i < a.size(); ++i) a[i] = uint8_t(i * 7 + 1);
      for (size_t i = 0; i < b.size(); ++i) b[i] = uint8_t(i * 13 + 5);
      auto rd = [&](uint64_t addr, size_t len) {
        got.assign(len, 0);
        if (direct) bus.read_direct(addr, len, [&](const uint8_t* p) { std::memcpy(got.data(), p, len); });
        else bus.read(addr, got.data(), len);
        log.t.push_back(bus.take_local_time());
      };
      bus.write(0x10000, a.data(), a.size());
      log.t.push_back(bus.take_local_time());
      rd(0x10000, a.size());
      log.data_ok = log.data_ok && got == a;
      if (direct) bus.write_direct(0x30000, b.size(), [&](uint8_t* p) { std::memcpy(p, b.data(), b.size()); });
      else bus.write(0x30000, b.data(), b.size());
      log.t.push_back(bus.take_local_time());
      rd(0x30000, b.size());
      log.data_ok = log.data_ok && got == b;
      rd(0x30010, 100);  // unaligned, all hits
      log.data_ok = log.data_ok && std::equal(got.begin(), got.end(), b.begin() + 0x10);
      rd(0x10000, 4096);  // evicted by now: misses, dirty write-backs
      log.data_ok = log.data_ok && std::equal(got.begin(), got.end(), a.begin());
      try {
        rd(uint64_t(64) << 20, 64);  // past the end of DRAM (exact_cfg: 64 MiB)
      } catch (const rtgs::platform::BusError&) {
        log.error_thrown = true;
      }
    };
  };
  Log plain, dmi, nodmi;
  DirectSystem s_plain("plain", cfg, true), s_dmi("dmi", cfg, true), s_nodmi("nodmi", cfg, false);
  s_plain.script = script(false, plain);
  s_dmi.script = script(true, dmi);
  s_nodmi.script = script(true, nodmi);
  sc_start();
  REQUIRE((s_plain.ran && s_dmi.ran && s_nodmi.ran));
  for (const Log* l : {&plain, &dmi, &nodmi}) {
    CHECK(l->data_ok);
    CHECK(l->error_thrown);
  }
  CHECK(dmi.t == plain.t);
  CHECK(nodmi.t == plain.t);
  for (const DirectSystem* s : {&s_dmi, &s_nodmi}) {
    const auto &x = s->c.stats().total, &y = s_plain.c.stats().total;
    CHECK(x.line_hits == y.line_hits);
    CHECK(x.line_misses == y.line_misses);
    CHECK(x.writebacks == y.writebacks);
    CHECK(x.bytes_read == y.bytes_read);
    CHECK(x.bytes_written == y.bytes_written);
    CHECK(s->c.stats().fill_bytes == s_plain.c.stats().fill_bytes);
    CHECK(s->dram.stats().bytes_read == s_plain.dram.stats().bytes_read);
    CHECK(s->dram.stats().bytes_written == s_plain.dram.stats().bytes_written);
    CHECK(s->bus.stats().bytes_read == s_plain.bus.stats().bytes_read);
    CHECK(s->bus.stats().errors == s_plain.bus.stats().errors);
  }
  CHECK(s_plain.c.stats().total.writebacks > 0);  // the script exercised write-backs
  CHECK(s_dmi.c.stats().functional_dmi > 0);     // and the DMI path
}

namespace {
struct GatherProbe : sc_module {
  rtgs::platform::BusMaster bus;
  std::function<void(rtgs::platform::BusMaster&)> body;
  explicit GatherProbe(sc_module_name n) : sc_module(n), bus(std::string(name()), rtgs::platform::kInitRtgs) {
    bus.set_auto_sync(false);
    SC_THREAD(run);
  }
  void run() { body(bus); }
};

// 64-byte lines, 4 ns hit, 2 ns per further line.
rtgs::platform::CacheParams gather_params(uint64_t size_bytes, unsigned ways) {
  rtgs::platform::CacheParams p;
  p.size_bytes = size_bytes;
  p.line_bytes = 64;
  p.ways = ways;
  p.hit_latency = sc_time(4, SC_NS);
  p.line_interval = sc_time(2, SC_NS);
  return p;
}

// Two probes, each driving its own cache over its own 40 ns memory (one access stream, two
// cache configurations or two ways of issuing it).
struct TwoCaches {
  Cache c1, c2;
  rtgs::platform::Memory m1, m2;
  GatherProbe a, b;
  TwoCaches(const rtgs::platform::CacheParams& p1, const rtgs::platform::CacheParams& p2, uint64_t mem_bytes)
      : c1("c1", p1), c2("c2", p2), m1("m1", mem_bytes, sc_time(40, SC_NS), sc_time(40, SC_NS)),
        m2("m2", mem_bytes, sc_time(40, SC_NS), sc_time(40, SC_NS)), a("a"), b("b") {
    c1.mem.bind(m1.socket);
    c2.mem.bind(m2.socket);
    a.bus.socket.bind(c1.socket);
    b.bus.socket.bind(c2.socket);
  }
};
}  // namespace

TEST_CASE("Set sampling estimates an exact cache's hit rate and traffic", "[cache][sampling]") {
  // The same access stream (scattered 48-byte records from a 600 KB array, a 6 KB area written
  // then read back, like the REs' fetches and R&B traffic) through an exact 80 KB cache and
  // one simulating 1/8 of its sets.
  const rtgs::platform::CacheParams p = gather_params(80 * 1024, 8);
  rtgs::platform::CacheParams q = p;
  q.sample = 8;
  TwoCaches sys(p, q, 4 << 20);
  Cache& exact = sys.c1;
  Cache& sampled = sys.c2;
  GatherProbe& a = sys.a;
  GatherProbe& b = sys.b;
  auto body = [](rtgs::platform::BusMaster& bus) {
    std::mt19937 rng(7);
    std::vector<rtgs::platform::GatherPiece> recs, area;
    for (int round = 0; round < 3000; ++round) {
      recs.clear();
      const uint32_t base = uint32_t(rng() % 12000);
      for (int e = 0; e < 300; ++e) recs.push_back({uint64_t((base + rng() % 600) % 12500) * 48, 48});
      bus.gather(tlm::TLM_READ_COMMAND, 0, recs);
      bus.take_local_time();
      area.assign(1, {0x100000 + uint64_t(round % 16) * 8192, 6144});
      bus.gather(tlm::TLM_WRITE_COMMAND, 0, area);
      bus.gather(tlm::TLM_READ_COMMAND, 0, area);
      bus.take_local_time();
    }
  };
  a.body = body;
  b.body = body;
  sc_start();
  const auto& e = exact.stats();
  const auto& s = sampled.stats();
  INFO("exact hit rate " << e.total.hit_rate() << ", sampled " << s.total.hit_rate());
  CHECK(e.total.hit_rate() > 0.2);
  CHECK(e.total.hit_rate() < 0.95);
  CHECK(std::abs(s.total.hit_rate() - e.total.hit_rate()) < 0.03);
  // About 1/8 of the lines simulated; the traffic they stand for within a few per cent.
  const double walked = double(s.total.line_hits + s.total.line_misses) / double(e.total.line_hits + e.total.line_misses);
  CHECK(walked > 0.09);
  CHECK(walked < 0.16);
  CHECK(double(s.fill_bytes) == Approx(double(e.fill_bytes)).epsilon(0.08));
  CHECK(double(s.writeback_bytes) == Approx(double(e.writeback_bytes)).epsilon(0.08));
  CHECK(s.sample == 8);
}

TEST_CASE("Set sampling needs whole sets: an incompatible geometry is refused", "[cache][sampling]") {
  rtgs::platform::CacheParams p;
  p.size_bytes = 20 * 1024;  // 8 ways of 64 B: 40 sets x 64 B = 2.5 KB, not a multiple of 8 x 128 B
  p.line_bytes = 64;
  p.ways = 8;
  p.sample = 8;
  CHECK_THROWS_WITH(Cache("c", p), Catch::Contains("set sampling by 8"));
  rtgs::Config cfg;
  cfg.gcache.size_kb = 20;
  CHECK_THROWS_WITH(rtgs::config_validate(cfg), Catch::Contains("sim.memory_sample 8 needs gcache"));
  cfg.sim.memory_sample = 1;
  CHECK_NOTHROW(rtgs::config_validate(cfg));
}

TEST_CASE("A gather's summary, given or computed, gives the same walk and empty or outside pieces are errors", "[cache]") {
  // Scattered records and a contiguous area, once with the bus summarising the pieces and once
  // with the caller's summary (as the REs pass their fetch streams' prefix summaries).
  const rtgs::platform::CacheParams p = gather_params(16 * 1024, 4);
  TwoCaches sys(p, p, 1 << 20);
  Cache& c1 = sys.c1;
  Cache& c2 = sys.c2;
  GatherProbe& a = sys.a;
  GatherProbe& b = sys.b;
  std::vector<sc_time> ta, tb;
  int errors = 0;
  Cache::Stats before;
  auto body = [&](rtgs::platform::BusMaster& bus, bool given, std::vector<sc_time>& times) {
    std::mt19937 rng(3);
    std::vector<rtgs::platform::GatherPiece> recs;
    for (int round = 0; round < 200; ++round) {
      recs.clear();
      for (int e = 0; e < 40; ++e) recs.push_back({uint64_t(rng() % 4000) * 48, 48});
      recs.push_back({200000 + uint64_t(round % 4) * 4096, 3000});
      const rtgs::platform::GatherSummary s = rtgs::platform::summarize(recs.data(), recs.size());
      bus.gather(round % 3 ? tlm::TLM_READ_COMMAND : tlm::TLM_WRITE_COMMAND, 0, recs.data(), recs.size(), false,
                 nullptr, given ? &s : nullptr);
      times.push_back(bus.take_local_time());
    }
    if (!given) return;
    before = c2.stats();  // (the refused requests below may still walk lines)
    // An empty piece, and a (wrong) summary whose extent reaches past memory, are refused.
    const rtgs::platform::GatherPiece empty[2] = {{0, 48}, {96, 0}};
    const rtgs::platform::GatherPiece one[1] = {{0, 48}};
    rtgs::platform::GatherSummary wrong = rtgs::platform::summarize(one, 1);
    CHECK(wrong.bytes == 48);
    CHECK(wrong.extent == 48);
    CHECK_FALSE(wrong.empty_piece);
    CHECK(rtgs::platform::summarize(empty, 2).empty_piece);
    for (int k = 0; k < 2; ++k) {
      try {
        bus.gather(tlm::TLM_READ_COMMAND, 0, k == 0 ? empty : one, k == 0 ? 2 : 1, false, nullptr,
                   k == 0 ? nullptr : &(wrong = {48, 2u << 20, false}));
      } catch (const rtgs::platform::BusError&) {
        ++errors;
      }
    }
  };
  a.body = [&](rtgs::platform::BusMaster& bus) { body(bus, false, ta); };
  b.body = [&](rtgs::platform::BusMaster& bus) { body(bus, true, tb); };
  sc_start();
  CHECK(ta == tb);
  CHECK(c1.stats().total.line_hits == before.total.line_hits);
  CHECK(c1.stats().total.line_misses == before.total.line_misses);
  CHECK(c1.stats().total.bytes_read == before.total.bytes_read);
  CHECK(c1.stats().total.bytes_written == before.total.bytes_written);
  CHECK(c1.stats().fill_bytes == before.fill_bytes);
  CHECK(c1.stats().writeback_bytes == before.writeback_bytes);
  CHECK(c1.stats().total.line_hits > 0);
  CHECK(c1.stats().writeback_bytes > 0);
  CHECK(errors == 2);
  CHECK(c2.stats().errors == 2);
}

namespace {
// Scattered 48-byte records and 16-byte rows (as the REs' observation reads), some pieces
// repeating a line, with writes in between; c1 walks the pieces, c2 the SampledWalk built by
// SampledLines. Every completion time, the hits, misses, fills and write-backs must match; a
// walk for another base or sampling falls back to the pieces.
void check_sampled_walk(unsigned sample) {
  {
    rtgs::platform::CacheParams p = gather_params(32 * 1024, 4);
    p.sample = sample;
    TwoCaches sys(p, p, 4 << 20);
    std::vector<sc_time> ta, tb;
    uint64_t reads = 0;
    auto body = [&](rtgs::platform::BusMaster& bus, bool walked, std::vector<sc_time>& times) {
      std::mt19937 rng(11);
      std::vector<rtgs::platform::GatherPiece> recs;
      rtgs::platform::SampledLines sl;
      const rtgs::platform::LineSampling s = sys.c2.line_sampling();
      for (int round = 0; round < 300; ++round) {
        recs.clear();
        const bool write = round % 5 == 4;
        for (int e = 0; e < 30; ++e) {
          if (rng() % 3 == 0) recs.push_back({uint64_t(rng() % 2000) * 640 + 16 * (rng() % 4), 16});
          else recs.push_back({uint64_t(rng() % 9000) * 48, 48});
          if (rng() % 6 == 0) recs.push_back(recs.back());  // the same line again at once
        }
        const uint64_t base = 4096 * uint64_t(round % 3);
        rtgs::platform::SampledWalk w;
        if (walked) {
          sl.clear();
          for (const auto& r : recs) sl.add(base + r.offset, r.len, s);
          w = {sl.lines.data(), sl.n, sl.all, sl.rep, base, s};
          if (round % 7 == 6) w.base += 64;             // another payload address: ignored
          if (round % 11 == 10) w.sampling.sample *= 2;  // another sampling: ignored
        }
        bus.post(write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND, base, recs.data(), recs.size(), !write,
                 /*persistent=*/true, nullptr, nullptr, walked ? &w : nullptr);
        if (!write) times.push_back(bus.await(SC_ZERO_TIME));
        if (walked && !write && round % 7 != 6 && round % 11 != 10) ++reads;
        if (write) wait(sc_time(10, SC_NS));
      }
    };
    sys.a.body = [&](rtgs::platform::BusMaster& bus) { body(bus, false, ta); };
    sys.b.body = [&](rtgs::platform::BusMaster& bus) { body(bus, true, tb); };
    sc_start();
    const auto &x = sys.c1.stats(), &y = sys.c2.stats();
    CHECK(ta == tb);
    CHECK(x.total.line_hits == y.total.line_hits);
    CHECK(x.total.line_misses == y.total.line_misses);
    CHECK(x.total.evictions == y.total.evictions);
    CHECK(x.fill_bytes == y.fill_bytes);
    CHECK(x.writeback_bytes == y.writeback_bytes);
    CHECK(x.total.bytes_read == y.total.bytes_read);
    CHECK(x.total.line_hits > 0);
    CHECK(x.total.evictions > 0);
    CHECK(x.sampled_walks == 0);
    CHECK(y.sampled_walks == reads);
    CHECK(reads > 100);
  }
}
}  // namespace

TEST_CASE("A gather's precomputed sampled walk gives the pieces' walk (1/8 of the sets), a mismatched one is ignored",
          "[cache][sampling]") {
  check_sampled_walk(8);
}

TEST_CASE("A gather's precomputed walk gives the pieces' walk with every set simulated", "[cache][sampling]") {
  check_sampled_walk(1);
}

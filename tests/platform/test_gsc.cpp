// The Gaussian Sharing Cache as a running unit: its port process serves queued requests at their
// own time, one port at a time, oldest first; requesters' slots bound what they have in flight.
#include <catch2/catch.hpp>

#include <algorithm>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <systemc>
#include <tlm>

#include "rtgs/common/config.hpp"
#include "rtgs/modules/gsc.hpp"
#include "rtgs/platform/bus_master.hpp"
#include "rtgs/platform/memory.hpp"
#include "rtgs/platform/sim.hpp"
#include "rtgs/platform/tlm_ext.hpp"

using namespace sc_core;
using rtgs::platform::BusMaster;
using rtgs::platform::GatherPiece;

namespace {

// 1 port of 64 B per 2 ns cycle (500 MHz), 2-cycle hits, exact tags, no lookahead; memory answers in 10 ns.
rtgs::Config gsc_cfg(int ports = 1, int bytes_per_cycle = 64, int lookahead_cycles = 0) {
  rtgs::Config cfg;
  cfg.sim.memory_sample = 1;
  cfg.sim.gsc_lookahead_cycles = lookahead_cycles;  // 0: the port process runs at each port's free time
  cfg.gcache.ports = ports;
  cfg.gcache.bytes_per_cycle = bytes_per_cycle;
  return cfg;
}

struct Requester : sc_module {
  BusMaster bus;
  std::function<void(Requester&)> script;
  Requester(sc_module_name n) : sc_module(n), bus(std::string(n) + ".bus", rtgs::platform::kInitRtgs) {
    bus.set_auto_sync(false);
    SC_THREAD(run);
  }
  void run() {
    if (script) script(*this);
  }
};

struct System {
  rtgs::modules::GaussianSharingCache gsc;
  rtgs::platform::Memory mem;
  std::vector<std::unique_ptr<Requester>> req;
  System(const rtgs::Config& cfg, int requesters)
      : gsc("gsc", cfg), mem("mem", 1 << 20, sc_time(10, SC_NS), sc_time(10, SC_NS)) {
    gsc.mem.bind(mem.socket);
    for (int i = 0; i < requesters; ++i) {
      req.push_back(std::make_unique<Requester>(("r" + std::to_string(i)).c_str()));
      req.back()->bus.socket.bind(gsc.socket);
    }
  }
};

// `n` contiguous 64 B lines from the request's base, as one piece.
std::vector<GatherPiece> lines(unsigned n) {
  std::vector<GatherPiece> v;
  rtgs::platform::push_piece(v, 0, n * 64u);
  return v;
}

// A split read of `n` lines at `base` that the requester then waits for; returns its data's arrival.
sc_time read_and_await(Requester& r, uint64_t base, unsigned n) {
  r.bus.post(tlm::TLM_READ_COMMAND, base, lines(n), /*need=*/true);
  return r.bus.await(SC_ZERO_TIME);
}

}  // namespace

TEST_CASE("GSC: one port serves two requests issued together one after the other, oldest first", "[gsc]") {
  auto cfg = gsc_cfg();
  rtgs::platform::sim_setup(cfg);
  System s(cfg, 2);
  sc_time ready[2];
  for (int i = 0; i < 2; ++i)
    s.req[size_t(i)]->script = [&, i](Requester& r) {
      ready[i] = read_and_await(r, uint64_t(i) * 0x10000, 8);
    };
  sc_start();
  // Each request holds the port for 8 lines x 64 B / 64 B per cycle = 8 cycles = 16 ns: the
  // second is served 16 ns after the first, with the same latency after that.
  CHECK(ready[0] > SC_ZERO_TIME);
  CHECK(ready[1] - ready[0] == sc_time(16, SC_NS));
  CHECK(s.gsc.stats().port_wait == sc_time(16, SC_NS));
  CHECK(s.gsc.stats().port_busy == sc_time(32, SC_NS));
  CHECK(s.gsc.queue_stats().requests == 2);
  CHECK(s.gsc.queue_stats().waited == 1);
  CHECK(s.gsc.queue_stats().max_depth == 2);
}

TEST_CASE("GSC: a request is served at its issue time, not when its requester's code ran", "[gsc]") {
  auto cfg = gsc_cfg();
  rtgs::platform::sim_setup(cfg);
  System s(cfg, 2);
  sc_time late_ready, early_ready, late_served;
  // r0 issues (in its code first) a request whose time is 100 ns; r1 issues one at 50 ns. The
  // port serves r1's first: it is older.
  s.req[0]->script = [&](Requester& r) {
    r.bus.advance(sc_time(100, SC_NS));
    r.bus.post(tlm::TLM_READ_COMMAND, 0, lines(4), true);
    late_served = sc_time_stamp();
    late_ready = r.bus.await(SC_ZERO_TIME);
  };
  s.req[1]->script = [&](Requester& r) {
    wait(sc_time(50, SC_NS));
    early_ready = read_and_await(r, 0x8000, 4);
  };
  sc_start();
  CHECK(late_served == sc_time(100, SC_NS));  // post() waited for the request's own time
  CHECK(early_ready < sc_time(100, SC_NS));
  CHECK(late_ready > sc_time(100, SC_NS));
  CHECK(s.gsc.stats().port_wait == SC_ZERO_TIME);  // r1's 4 lines left the port at 58 ns
}

TEST_CASE("GSC: a requester with every slot in flight waits until the port takes one", "[gsc]") {
  // A 1 B/cycle port: a 64 B write holds it 64 cycles = 128 ns. Ten posted writes at 0: the
  // port takes the first at 0, the second at 128 ns; the tenth finds 8 in flight until then.
  auto cfg = gsc_cfg(1, 1);
  rtgs::platform::sim_setup(cfg);
  System s(cfg, 1);
  sc_time posted_at;
  s.req[0]->script = [&](Requester& r) {
    for (int i = 0; i < 10; ++i) r.bus.post(tlm::TLM_WRITE_COMMAND, uint64_t(i) * 64, lines(1), /*need=*/false);
    posted_at = sc_time_stamp();
  };
  sc_start();
  CHECK(posted_at == sc_time(128, SC_NS));
  CHECK(s.req[0]->bus.slot_wait() == sc_time(128, SC_NS));
  CHECK(s.gsc.queue_stats().requests == 10);
  CHECK(s.gsc.stats().port_busy == sc_time(10 * 128, SC_NS));
  CHECK(s.req[0]->bus.stats().writes == 10);
  CHECK(s.req[0]->bus.stats().bytes_written == 640);
}

TEST_CASE("GSC: a blocking requester waits in the same queue as split ones", "[gsc]") {
  auto cfg = gsc_cfg();
  rtgs::platform::sim_setup(cfg);
  System s(cfg, 2);
  sc_time split_ready, blocking_resumed, blocking_done;
  s.req[0]->script = [&](Requester& r) {
    split_ready = read_and_await(r, 0, 16);  // 32 ns of the port
  };
  s.req[1]->script = [&](Requester& r) {
    wait(SC_ZERO_TIME);  // after r0's request
    uint8_t buf[64];
    r.bus.read(0x9000, buf, 64);
    blocking_resumed = sc_time_stamp();
    blocking_done = blocking_resumed + r.bus.take_local_time();
  };
  sc_start();
  CHECK(blocking_resumed == sc_time(32, SC_NS));  // held until the port took its read
  CHECK(blocking_done > blocking_resumed);
  CHECK(split_ready > SC_ZERO_TIME);
  CHECK(s.gsc.queue_stats().waited == 1);
}

TEST_CASE("GSC: a split request that fails reaches its requester as a BusError at its await", "[gsc]") {
  auto cfg = gsc_cfg();
  rtgs::platform::sim_setup(cfg);
  System s(cfg, 1);
  bool thrown = false, posted = false;
  s.req[0]->script = [&](Requester& r) {
    r.bus.post(tlm::TLM_READ_COMMAND, 2 << 20, lines(1), true);  // past the 1 MiB memory
    posted = true;
    try {
      r.bus.await(SC_ZERO_TIME);
    } catch (const rtgs::platform::BusError&) {
      thrown = true;
    }
  };
  sc_start();
  CHECK(posted);
  CHECK(thrown);
  CHECK(s.req[0]->bus.stats().errors == 1);
}

namespace {
// Four requesters, one port, 8-line requests (16 ns of the port each) at 0, 0 (blocking), 5 and
// 40 ns. Returns each one's data arrival and the summed port wait.
std::vector<sc_time> lookahead_scenario(int lookahead) {
  auto cfg = gsc_cfg(1, 64, lookahead);
  rtgs::platform::sim_setup(cfg);
  System s(cfg, 4);
  std::vector<sc_time> t(4);
  for (int i = 0; i < 4; ++i)
    s.req[size_t(i)]->script = [&t, i](Requester& r) {
      wait(sc_time(i == 3 ? 40 : i == 2 ? 5 : 0, SC_NS));
      if (i == 1) {  // a blocking requester
        uint8_t buf[512];
        r.bus.read(0x20000, buf, 512);
        t[1] = sc_time_stamp() + r.bus.take_local_time();
        return;
      }
      t[size_t(i)] = read_and_await(r, uint64_t(i) * 0x10000, 8);
    };
  sc_start();
  t.push_back(s.gsc.stats().port_wait);
  return t;
}
}  // namespace

TEST_CASE("GSC: without lookahead the port process serves each request at its port's free time", "[gsc]") {
  const auto t = lookahead_scenario(0);
  // The first request served (of the two at 0) has its 8 lines at 4 + 7 x 2 = 18 ns; each next
  // one is served 16 ns later: 34, then r2 (at 5 ns) at 32 -> 50, r3 (at 40 ns) at 48 -> 66.
  CHECK(std::min(t[0], t[1]) == sc_time(18, SC_NS));
  CHECK(std::max(t[0], t[1]) == sc_time(34, SC_NS));
  CHECK(t[2] == sc_time(50, SC_NS));
  CHECK(t[3] == sc_time(66, SC_NS));
  CHECK(t[4] == sc_time(16 + 27 + 8, SC_NS));  // the waits: 16, 32 - 5, 48 - 40
}

TEST_CASE("GSC: with lookahead the port process gives the same times as without", "[gsc]") {
  const auto t = lookahead_scenario(64);
  CHECK(std::min(t[0], t[1]) == sc_time(18, SC_NS));
  CHECK(std::max(t[0], t[1]) == sc_time(34, SC_NS));
  CHECK(t[2] == sc_time(50, SC_NS));
  CHECK(t[3] == sc_time(66, SC_NS));
  CHECK(t[4] == sc_time(16 + 27 + 8, SC_NS));
}

// The RTGS units as SystemC modules, each in a small testbench: bounded FIFOs back-pressure
// their producers, a Rendering Engine's fetches go through the Gaussian Sharing Cache (and hit
// it on a second pass), its subtile cycles are the hand-derived pipeline figures, a GMU holds
// an RE until its last gradient batch is taken, a Stage Buffer of a few entries spills and
// refills through its own socket, and L2 atomics to one address serialise.
#include <catch2/catch.hpp>

#include <systemc>

#include "rtgs/common/config.hpp"
#include "rtgs/modules/units.hpp"
#include "rtgs/platform/cache.hpp"
#include "rtgs/platform/memory.hpp"
#include "rtgs/platform/sim.hpp"
#include "rtgs/timing/iteration_model.hpp"

using namespace sc_core;
using namespace rtgs;
using rtgs::modules::Fifo;

namespace {

const sc_time kCycle(2, SC_NS);  // 500 MHz

struct BusProbe : sc_module {
  platform::BusMaster bus;
  std::function<void(platform::BusMaster&)> body;
  explicit BusProbe(sc_module_name n) : sc_module(n), bus(std::string(name()), platform::kInitRtgs) {
    bus.set_auto_sync(false);
    SC_THREAD(run);
  }
  void run() { body(bus); }
};

struct Thread : sc_module {
  std::function<void()> body;
  explicit Thread(sc_module_name n, std::function<void()> b) : sc_module(n), body(std::move(b)) { SC_THREAD(run); }
  void run() { body(); }
};

// One tile of one 4x4 subtile whose 16 pixels each walk `visited` entries and blend `blended`.
struct OneSubtile {
  timing::TimingParams params;
  timing::IterationInput in;
  std::vector<timing::GradientStats> grads;
  std::vector<uint32_t> list;
  std::vector<std::vector<platform::GatherPiece>> pieces;
  std::vector<std::vector<uint32_t>> piece_end;
  modules::IterationWork work;

  OneSubtile(const Config& cfg, uint32_t visited, uint32_t blended, uint32_t n_gauss = 64) {
    params = timing::TimingParams::from_config(cfg);
    timing::SubtileWorkload s;
    s.work.visited.assign(16, visited);
    s.work.blended.assign(16, blended);
    s.work.n_contrib.assign(16, visited);
    in.subtiles.push_back(s);
    for (uint32_t e = 0; e < n_gauss; ++e) list.push_back(e);
    std::vector<uint32_t> ids(list.begin(), list.begin() + visited);
    in.tile_gaussians.push_back(std::vector<uint32_t>(ids.begin() + (visited - blended), ids.end()));
    timing::GradientStats gs;
    gs.gradients = 16 * blended;
    gs.unique = blended;
    gs.max_same = 16;
    grads.push_back(gs);
    work.params = &params;
    work.in = &in;
    work.grads = &grads;
    work.list = list.data();
    work.gaussians = n_gauss;
    modules::SubtileGeom g;
    g.list_begin = 0;
    g.list_end = n_gauss;
    g.fetch_entries = visited;
    g.bp_entries = visited;
    g.rb_values = 16 * blended;
    g.w = g.h = 4;
    work.geom.push_back(g);
    work.tile_subtiles = {1};
    auto& a = work.addr;
    a.records = 0x10000;
    a.list = 0x10000 + 48 * uint64_t(n_gauss);
    a.width = a.height = 4;
    a.grad = a.scores = 0x40000;
    a.grad_records = 0x41000;
    a.rb_rings = 0x60000;
    a.rb_ring_bytes = 16384;
    a.rb_value_bytes = 12;
    pieces.resize(1);
    piece_end.resize(1);
    modules::build_fetch_stream(list.data(), visited, a.list, a.list + 4 * uint64_t(n_gauss), a.records, 64, 48,
                                pieces[0], piece_end[0]);
    work.tile_pieces = &pieces;
    work.tile_piece_end = &piece_end;
  }
};

}  // namespace

TEST_CASE("a full FIFO stalls its producer until the consumer makes room", "[units]") {
  Fifo<int> f("f", 2);
  sc_time producer_done;
  std::vector<std::pair<int, sc_time>> got;
  Thread prod("prod", [&] {
    for (int i = 0; i < 5; ++i) f.write(i);
    producer_done = sc_time_stamp();
  });
  Thread cons("cons", [&] {
    for (int i = 0; i < 5; ++i) {
      wait(10, SC_NS);
      got.push_back({f.read(), sc_time_stamp()});
    }
  });
  sc_start();
  // Items 0 and 1 fit; items 2, 3, 4 each wait for the pop at 10, 20, 30 ns.
  CHECK(producer_done == sc_time(30, SC_NS));
  CHECK(f.stats().full_stalls == 3);
  CHECK(f.stats().write_stall == sc_time(30, SC_NS));
  CHECK(f.stats().max_level == 2);
  REQUIRE(got.size() == 5);
  for (int i = 0; i < 5; ++i) CHECK(got[size_t(i)].first == i);
  CHECK(f.stats().read_wait == SC_ZERO_TIME);  // the consumer never found it empty
}

TEST_CASE("L2 atomics to one address serialise, to distinct addresses run in parallel", "[units]") {
  platform::CacheParams cp;
  cp.size_bytes = 64 * 1024;
  cp.line_bytes = 128;
  cp.ways = 4;
  cp.hit_latency = sc_time(20, SC_NS);
  cp.line_interval = SC_ZERO_TIME;
  cp.execute_atomics = true;
  cp.atomic_units = 16;
  cp.atomic_rmw = sc_time(8, SC_NS);
  platform::Cache l2("l2", cp);
  platform::Memory mem("mem", 1 << 20, sc_time(50, SC_NS), sc_time(50, SC_NS));
  l2.mem.bind(mem.socket);
  BusProbe probe("probe");
  probe.bus.socket.bind(l2.socket);
  sc_time same, distinct;
  probe.body = [&](platform::BusMaster& bus) {
    std::vector<platform::GatherPiece> warm{{0, 4096}};
    bus.gather(tlm::TLM_READ_COMMAND, 0, warm);  // the lines resident: no fills below
    wait(bus.take_local_time());
    std::vector<platform::GatherPiece> one(16, platform::GatherPiece{128, 40});
    bus.gather(tlm::TLM_WRITE_COMMAND, 0, one, /*atomic=*/true);
    same = bus.take_local_time();
    wait(same);
    std::vector<platform::GatherPiece> many;
    for (uint64_t i = 0; i < 16; ++i) many.push_back({256 + 40 * i, 40});
    bus.gather(tlm::TLM_WRITE_COMMAND, 0, many, /*atomic=*/true);
    distinct = bus.take_local_time();
  };
  sc_start();
  // Hit path: 20 ns; then 16 RMWs of 8 ns one after the other, or all at once on 16 units.
  CHECK(same == sc_time(20 + 16 * 8, SC_NS));
  CHECK(distinct == sc_time(20 + 8, SC_NS));
  CHECK(l2.stats().atomic_ops == 32);
  CHECK(l2.stats().atomic_conflicts == 15);
  CHECK(probe.bus.stats().atomics == 32);
}

TEST_CASE("a Rendering Engine spends the hand-derived subtile cycles and hits the GSC on a second pass", "[units]") {
  Config cfg;
  platform::sim_setup(cfg);
  OneSubtile w(cfg, /*visited=*/10, /*blended=*/10);
  modules::UnitContext ctx;
  ctx.cycle = kCycle;
  ctx.work = &w.work;
  ctx.generation = 1;
  platform::CacheParams gp = platform::Cache::gcache_params(cfg);
  gp.ports = 0;
  platform::Cache gsc("gsc", gp);
  platform::Memory mem("mem", 1 << 20, sc_time(500, SC_NS), sc_time(500, SC_NS));
  gsc.mem.bind(mem.socket);
  modules::RenderingEngine re("re", 0, ctx);
  re.bus.socket.bind(gsc.socket);
  Fifo<modules::SubtileJob> jobs("jobs", 1);
  Fifo<modules::SubtileDone> done("done", 1);
  Fifo<modules::GradPacket> grads("grads", 1);
  re.jobs = &jobs;
  re.done = &done;
  re.grads = &grads;
  const timing::Pairing pairs = timing::default_pairing(16);
  std::vector<sc_time> took;
  std::vector<uint64_t> hits, misses;
  Thread gmu("gmu", [&] {  // takes every packet at once: ingest = the end of the BP
    for (;;) {
      auto p = grads.read();
      if (p.end) continue;
      *p.ingest_time = p.bp_end;
      *p.processed = true;
      p.ingested->notify();
    }
  });
  Thread wsu("wsu", [&] {
    for (int pass = 0; pass < 2; ++pass) {
      const uint64_t h0 = gsc.stats().total.line_hits, m0 = gsc.stats().total.line_misses;
      const sc_time t0 = sc_time_stamp();
      jobs.write({0, &pairs, false});
      done.read();
      took.push_back(sc_time_stamp() - t0);
      hits.push_back(gsc.stats().total.line_hits - h0);
      misses.push_back(gsc.stats().total.line_misses - m0);
    }
    sc_stop();
  });
  sc_start();
  REQUIRE(took.size() == 2);
  // Forward: 8 pixel pairs on 8 Rendering Cores, max(12, 2 x 3) = 12 cycles per fragment pair
  // step: 10 x 12 = 120, + overhead 1 + drain (12 + 6 - 12 = 6) + loss 4 = 131. BP with R&B
  // reuse: max(2 x 4, 8) = 8 per step: 80 + drain 8 = 88. Subtile = 219 cycles.
  const auto t = timing::re_subtile_timing(w.params.re, w.in.subtiles[0].work, pairs, true);
  REQUIRE(t.bp_start == 131);
  REQUIRE(t.cycles == 219);
  // Second pass: every line hits (the tile-list lines, the 10 records, the R&B area), so the
  // compute bounds both phases: exactly 219 cycles.
  CHECK(misses[1] == 0);
  CHECK(hits[1] > 0);
  CHECK(took[1] == kCycle * 219.0);
  // First pass: the records and the list miss (500 ns memory): the forward phase waits for them.
  CHECK(misses[0] > 0);
  CHECK(took[0] > took[1]);
  CHECK(re.stats.memory_stall_cycles > 0);
  CHECK(re.stats.subtiles == 2);
  CHECK(re.stats.rb_values_written == 2 * 160);
  CHECK(re.stats.rb_values_read == 2 * 160);
  // Its own socket's traffic: list + records + R&B write + R&B read per pass.
  CHECK(re.bus.stats().transactions() == 2 * 3);
  // (the list line: 64 B; 10 records of 48 B; 160 R&B values of 12 B written and read)
  CHECK(re.bus.stats().bytes() == 2 * (64 + 10 * 48 + 2 * 160 * 12));
}

TEST_CASE("a GMU takes a subtile's last gradient batch at the end of its BP and merges 11 cycles later", "[units]") {
  Config cfg;
  OneSubtile w(cfg, 10, 2);  // G = 32 gradients: 2 batches of 16
  modules::UnitContext ctx;
  ctx.cycle = kCycle;
  ctx.work = &w.work;
  modules::GradientMergingUnit gmu("gmu", 0, 1, 1, 4, ctx);
  sc_event ack;
  sc_time ingest, acked;
  bool processed = false;
  modules::MergedPacket out;
  sc_time out_at;
  Thread re("re", [&] {
    wait(kCycle * 10.0);
    const sc_time bp_end = sc_time_stamp() + kCycle * 100.0;
    gmu.inputs[0]->write({0, 0, sc_time_stamp(), bp_end, {}, &ack, &ingest, &processed, false, false});
    while (!processed) wait(ack);
    acked = sc_time_stamp();
  });
  Thread sb("sb", [&] {
    out = gmu.stage_queue.read();
    out_at = sc_time_stamp();
  });
  sc_start(kCycle * 1000.0);
  REQUIRE(processed);
  // B = 2 batches occupy the GMU 2 cycles from cycle 10; the last one leaves the RE at 110.
  CHECK(ingest == kCycle * 110.0);
  CHECK(out.ready == kCycle * (110.0 + 7 + 4));  // 7 Benes stages + 4 adder levels
  CHECK(out_at == kCycle * 10.0);                // handed to the stage queue when taken
  CHECK(gmu.stats.batches == 2);
  CHECK(gmu.stats.merge_adds == 30);
  CHECK(gmu.stats.busy_cycles == 2);
}

TEST_CASE("a Stage Buffer of two entries spills and refills through its own socket", "[units]") {
  Config cfg;
  platform::sim_setup(cfg);
  OneSubtile w(cfg, 4, 4, 8);
  // Three tiles, one subtile each: {0,1,2}, {0,1}, {2}. With two entries, tile 0's third
  // Gaussian makes a resident entry spill: the one used farthest ahead (1, next used after 0
  // in tile 1); tile 1 refills it (and its 0 leaves complete to make room).
  w.in.subtiles.assign(3, w.in.subtiles[0]);
  w.in.tile_gaussians = {{0, 1, 2}, {0, 1}, {2}};
  w.grads.assign(3, w.grads[0]);
  w.work.geom.assign(3, w.work.geom[0]);
  for (uint32_t k = 0; k < 3; ++k) w.work.geom[k].tile_index = k;
  w.work.tile_subtiles = {1, 1, 1};
  w.params.stage.capacity = 2;
  modules::UnitContext ctx;
  ctx.cycle = kCycle;
  ctx.work = &w.work;
  modules::StageBuffer sb("sb", 2, 1, 4, ctx);
  platform::Memory mem("mem", 1 << 20, sc_time(10, SC_NS), sc_time(10, SC_NS));
  sb.bus.socket.bind(mem.socket);
  Fifo<modules::MergedPacket> in("in", 8);
  sb.bind_input(in);
  std::vector<uint32_t> completed;
  Thread gmu("gmu", [&] {
    for (uint32_t k = 0; k < 3; ++k) in.write({k, sc_time_stamp() + kCycle * 5.0, false});
    in.write({0, {}, true});
  });
  Thread pe("pe", [&] {
    for (;;) {
      auto b = sb.to_pe[0]->read();
      if (b.end) break;
      completed.insert(completed.end(), b.ids.begin(), b.ids.end());
    }
  });
  sc_start();
  CHECK(sb.stats.spills == 1);
  CHECK(sb.stats.refills == 1);
  CHECK(sb.stats.completions == 3);
  CHECK(sb.stats.max_occupancy == 2);
  // The spill and the refill are its own socket's transactions, one entry (40 B) each.
  CHECK(sb.bus.stats().transactions() == 2);
  CHECK(sb.bus.stats().bytes() == 2 * 40);
  std::sort(completed.begin(), completed.end());
  CHECK(completed == std::vector<uint32_t>{0, 1, 2});
}

TEST_CASE("a full PE queue stalls the Stage Buffer", "[units]") {
  Config cfg;
  OneSubtile w(cfg, 40, 40, 64);  // one tile of 40 Gaussians: 3 batches of 16
  modules::UnitContext ctx;
  ctx.cycle = kCycle;
  ctx.work = &w.work;
  w.params.stage.unlimited = true;
  modules::StageBuffer sb("sb", 409, 1, 1, ctx);
  platform::Memory mem("mem", 1 << 20, sc_time(10, SC_NS), sc_time(10, SC_NS));
  sb.bus.socket.bind(mem.socket);
  Fifo<modules::MergedPacket> in("in", 8);
  sb.bind_input(in);
  Thread gmu("gmu", [&] {
    in.write({0, sc_time_stamp(), false});
    in.write({0, {}, true});
  });
  std::vector<sc_time> taken;
  Thread pe("pe", [&] {
    for (;;) {
      wait(kCycle * 100.0);  // a slow PE: one batch per 100 cycles
      auto b = sb.to_pe[0]->read();
      if (b.end) break;
      taken.push_back(sc_time_stamp());
    }
  });
  sc_start();
  REQUIRE(taken.size() == 3);
  // Batch 0 waits in the queue; batches 1 and 2 wait for room (100 cycles each).
  CHECK(sb.stats.batches == 3);
  CHECK(sb.stats.stall_cycles >= 200);
  CHECK(sb.to_pe[0]->stats().full_stalls >= 2);
}

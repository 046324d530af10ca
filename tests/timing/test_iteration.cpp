// Iteration roll-up: a hand-traced iteration and the "no technique switched off makes an
// iteration faster" property on random workloads.
#include <catch2/catch.hpp>

#include <random>

#include "rtgs/common/config.hpp"
#include "rtgs/timing/iteration_model.hpp"
#include "timing_test_util.hpp"

using namespace rtgs::timing;
using rtgs::timing::test::one_to_sixteen;
using rtgs::timing::test::work_from;

namespace {
/// One tile with one subtile: pixel p visits/blends p + 1 fragments with Gaussians 0..p.
IterationInput single_subtile(bool mapping) {
  IterationInput in;
  in.mapping = mapping;
  SubtileWorkload s;
  s.id = 0;
  s.work = work_from(one_to_sixteen());
  s.gradients.resize(16);
  for (std::uint32_t p = 0; p < 16; ++p)
    for (std::uint32_t g = 0; g <= p; ++g) s.gradients[p].push_back(g);
  in.subtiles.push_back(s);
  return in;
}
}  // namespace

TEST_CASE("timing: a one-subtile iteration, traced by hand", "[timing][iteration]") {
  rtgs::Config cfg;
  TimingParams p = TimingParams::from_config(cfg);
  SECTION("tracking, all techniques on, no WSU table yet") {
    const IterationTiming t = time_iteration(p, single_subtile(false));
    // RE: default pairs (2k, 2k+1) differ by 1 -> WSU changes nothing: 339 cycles (see
    // test_re_model), BP starts 203 in. REs start at the 18-cycle fill: [18, 357], BP at 221.
    CHECK(t.re_pipeline_fill == 18);
    CHECK(t.schedule[0].start == 18);
    CHECK(t.schedule[0].end == 357);
    CHECK(t.re_end == 357);
    // GMU: G = 136 (1 + ... + 16), U = 16, B = ceil(136/16) = 9. start 221, ingest
    // max(230, 357) = 357, end = tree end = 357 + 11 = 368.
    CHECK(t.merges[0].batches == 9);
    CHECK(t.merges[0].ingest_end == 357);
    CHECK(t.merge_end == 368);
    CHECK(t.rendering_end == 368);
    // Stage Buffer: 16 Gaussians complete at 368. PEs: one Gaussian each, 368 + 54 + 5 = 427.
    CHECK(t.stage.completions == 16);
    CHECK(t.stage.spills == 0);
    CHECK(t.pe_start == 368);
    CHECK(t.pe_end == 427);
    // Pose: 8 tree levels + 40 = 48 -> 475.
    CHECK(t.pose_end == 475);
    CHECK(t.total == 475);
    CHECK(t.re.busy == 339);
    CHECK(t.re.capacity == 16u * 475u);
    CHECK(t.pe.busy == 16u * 59u);
    CHECK(t.gmu.busy == 9);
    CHECK(t.busy_lane_cycles == 2720);
    CHECK(t.total_lane_cycles == 5120);
    CHECK(t.lane_idle_fraction == Approx(1.0 - 2720.0 / 5120.0));
    CHECK(t.re_load_spread == Approx(1.0 - 1.0 / 16.0));  // one busy RE out of 16
    CHECK(t.merge.merge_adds == 120);
    // Energy counters: 136 alpha exps (reuse: no recomputation); 120 merges x 10 adds.
    CHECK(t.energy.re.exp == 136);
    CHECK(t.energy.gmu.add == 1200);
    CHECK(t.energy.l2_atomic.add == 0);
    const EnergyReport e = iteration_energy(p, t);
    CHECK(e.total_j > 0);
    CHECK(e.static_j == Approx(0.5 * 475 / 500e6));
  }
  SECTION("mapping: Adam in the PEs, no pose") {
    const IterationTiming t = time_iteration(p, single_subtile(true));
    CHECK(t.pe_end == 368 + 54 + 5 + 6);  // 433
    CHECK(t.total == 433);
  }
  SECTION("atomics instead of the GMU") {
    cfg.tech.gmu = false;
    p = TimingParams::from_config(cfg);
    const IterationTiming t = time_iteration(p, single_subtile(false));
    // T = max(ceil(136/16) = 9, S = 16) x 4 = 64: [221, 285]; ingest max(285, 357) = 357;
    // end max(285, 357 + 4) + 20 = 381.
    CHECK(t.merges[0].service == 64);
    CHECK(t.merges[0].end == 381);
    CHECK(t.re_end == 357);
    // PE 381 + 59 = 440, pose + 48 = 488.
    CHECK(t.total == 488);
    CHECK(t.merge.atomic_ops == 136);
    CHECK(t.energy.l2_atomic.add == 1360);
  }
  SECTION("R&B reuse off recomputes alpha") {
    cfg.tech.rb_reuse = false;
    p = TimingParams::from_config(cfg);
    const IterationTiming t = time_iteration(p, single_subtile(false));
    CHECK(t.subtile_timing[0].cycles == 531);
    CHECK(t.energy.re.exp == 272);
  }
  SECTION("the WSU table of iteration 1 pairs heavy with light in iteration 2") {
    Wsu wsu(p.wsu);
    const IterationTiming t1 = time_iteration(p, single_subtile(false), &wsu);
    CHECK(t1.total == 475);
    CHECK(t1.wsu.served_default == 1);
    CHECK(t1.wsu.tables_written == 1);
    const IterationTiming t2 = time_iteration(p, single_subtile(false), &wsu);
    // RE: 201 cycles (test_re_model), BP at 18 + 1 + 109 + 6 + 4 = 138, end 18 + 201 = 219.
    // GMU: ingest max(138 + 9, 219) = 219, end 219 + 11 = 230. PE 230 + 59 = 289, pose 337.
    CHECK(t2.wsu.served_table == 1);
    CHECK(t2.wsu.pairs_used == 8);
    CHECK(t2.re_end == 219);
    CHECK(t2.merge_end == 230);
    CHECK(t2.total == 337);
  }
}

// ---- property: switching a technique off never makes an iteration faster -----------------

namespace {

IterationInput random_iteration(std::mt19937& rng, int tiles, std::uint32_t pool, bool mapping,
                                const IterationInput* previous) {
  IterationInput in;
  in.mapping = mapping;
  std::uniform_int_distribution<int> heavy(0, 40);
  for (int t = 0; t < tiles; ++t) {
    for (std::uint32_t s = 0; s < 16; ++s) {
      SubtileWorkload w;
      w.id = static_cast<std::uint32_t>(t) * 16 + s;
      w.tile = static_cast<std::uint32_t>(t);
      w.index_in_tile = s;
      w.work.visited.resize(16);
      w.work.blended.resize(16);
      w.work.n_contrib.resize(16);
      w.gradients.resize(16);
      const int scale = heavy(rng);
      for (size_t p = 0; p < 16; ++p) {
        std::uint32_t v;
        if (previous) {  // similar to the previous iteration: +-2 fragments
          const auto& pw = previous->subtiles[in.subtiles.size()].work;
          const int d = static_cast<int>(rng() % 5) - 2;
          v = static_cast<std::uint32_t>(std::max(0, static_cast<int>(pw.visited[p]) + d));
        } else {
          v = scale == 0 ? 0 : static_cast<std::uint32_t>(rng() % static_cast<std::uint32_t>(scale + 1));
        }
        const std::uint32_t b = v == 0 ? 0 : static_cast<std::uint32_t>(rng() % (v + 1));
        const std::uint32_t c = b + (v > b ? static_cast<std::uint32_t>(rng() % (v - b + 1)) : 0);
        w.work.visited[p] = v;
        w.work.blended[p] = b;
        w.work.n_contrib[p] = c;
        // BP fragments hit Gaussians of a pool local to the tile (neighbouring tiles overlap).
        for (std::uint32_t k = 0; k < b; ++k)
          w.gradients[p].push_back(static_cast<std::uint32_t>(t) * (pool / 2) + static_cast<std::uint32_t>(rng() % pool));
      }
      in.subtiles.push_back(std::move(w));
    }
  }
  return in;
}

struct Switches {
  bool v[5];  // re_pe_pipelining, rb_reuse, wsu_pairing, subtile_streaming, gmu
};

rtgs::Config with(const Switches& s) {
  rtgs::Config c;
  c.tech.re_pe_pipelining = s.v[0];
  c.tech.rb_reuse = s.v[1];
  c.tech.wsu_pairing = s.v[2];
  c.tech.subtile_streaming = s.v[3];
  c.tech.gmu = s.v[4];
  return c;
}

/// Second iteration of a frame (the WSU table comes from the first).
struct Workload {
  IterationInput it1, it2;
  std::vector<GradientStats> g1, g2;
};

Cycles total_cycles(const rtgs::Config& c, const Workload& w) {
  const TimingParams p = TimingParams::from_config(c);
  Wsu wsu(p.wsu);
  (void)time_iteration(p, w.it1, w.g1, &wsu);
  return time_iteration(p, w.it2, w.g2, &wsu).total;
}

}  // namespace

TEST_CASE("timing: switching any technique off never makes an iteration faster", "[timing][iteration][property]") {
  std::mt19937 rng(20250611);
  static const char* names[5] = {"re_pe_pipelining", "rb_reuse", "wsu_pairing", "subtile_streaming", "gmu"};
  int comparisons = 0;
  for (int c = 0; c < 300; ++c) {
    const int tiles = 1 + static_cast<int>(rng() % 4);
    const std::uint32_t pool = 8 + static_cast<std::uint32_t>(rng() % 120);
    const bool mapping = rng() % 2 == 0;
    Workload w;
    w.it1 = random_iteration(rng, tiles, pool, mapping, nullptr);
    w.it2 = random_iteration(rng, tiles, pool, mapping, &w.it1);
    w.g1 = gradient_stats(w.it1);
    w.g2 = gradient_stats(w.it2);
    // Base: all on for the first case of every 3, otherwise a random subset.
    Switches base{{true, true, true, true, true}};
    if (c % 3 != 0)
      for (bool& b : base.v) b = rng() % 2 == 0;
    const Cycles t_base = total_cycles(with(base), w);
    for (int k = 0; k < 5; ++k) {
      if (!base.v[k]) continue;
      Switches off = base;
      off.v[k] = false;
      const Cycles t_off = total_cycles(with(off), w);
      INFO("case " << c << ": switching " << names[k] << " off: " << t_off << " vs " << t_base);
      CHECK(t_off >= t_base);
      ++comparisons;
    }
    // Everything off is never faster than everything on.
    const Cycles all_on = total_cycles(with(Switches{{true, true, true, true, true}}), w);
    const Cycles all_off = total_cycles(with(Switches{{false, false, false, false, false}}), w);
    INFO("case " << c << ": all off " << all_off << " vs all on " << all_on);
    CHECK(all_off >= all_on);
  }
  CHECK(comparisons > 300);
}

TEST_CASE("timing: iteration timing is deterministic", "[timing][iteration]") {
  std::mt19937 rng(3);
  const IterationInput it = random_iteration(rng, 3, 50, false, nullptr);
  const TimingParams p = TimingParams::from_config(rtgs::Config{});
  const IterationTiming a = time_iteration(p, it), b = time_iteration(p, it);
  CHECK(a.total == b.total);
  CHECK(a.stage.evictions.size() == b.stage.evictions.size());
  CHECK(a.energy.re.mul == b.energy.re.mul);
}

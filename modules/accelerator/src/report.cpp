// Per-unit statistics of the accelerator as JSON (metrics defined in docs/units.md).
#include <algorithm>

#include "rtgs/modules/accelerator.hpp"

namespace rtgs::modules {

namespace {
template <class T>
nlohmann::json fifo_json(const Fifo<T>& f) {
  return {{"depth", f.capacity()},
          {"max_level", f.stats().max_level},
          {"writes", f.stats().writes},
          {"full_stalls", f.stats().full_stalls},
          {"write_stall_ns", f.stats().write_stall.to_seconds() * 1e9},
          {"read_wait_ns", f.stats().read_wait.to_seconds() * 1e9}};
}
nlohmann::json traffic(const platform::BusMaster& b) {
  return {{"transactions", b.stats().transactions()}, {"bytes", b.stats().bytes()}};
}
nlohmann::json activity_json(const Activity::Totals& t, const Clock& c) {
  nlohmann::json a;
  for (int s = 0; s < Activity::kStates; ++s) a[std::string(Activity::kNames[s]) + "_cycles"] = c.to_cycles_exact(t[size_t(s)]);
  return a;
}

/// Energy per level and per unit. `busy_s`: the accelerator's working time (its iterations), for
/// the plug-in's power while it works (dynamic over that time + leakage), the paper's quantity.
nlohmann::json energy_json(const timing::EnergyBreakdown& e, double busy_s, double leak_w) {
  using nlohmann::json;
  // Which unit holds which buffer.
  constexpr timing::UnitKind owner[timing::kBuffers] = {timing::kRe,    timing::kRe, timing::kRe, timing::kWsu,
                                                        timing::kStage, timing::kPe, timing::kPe};
  json by_unit = json::object();
  for (size_t u = 0; u < timing::kUnitKinds; ++u) {
    double sram = 0;
    for (size_t b = 0; b < timing::kBuffers; ++b)
      if (owner[b] == timing::UnitKind(u)) sram += e.buffer_j[b];
    if (u == timing::kGsc) sram = e.gsc_j;
    by_unit[timing::kUnitNames[u]] = {{"datapath_j", e.datapath_j[u]},
                                      {"sram_j", sram},
                                      {"static_j", e.static_j[u]},
                                      {"total_j", e.datapath_j[u] + sram + e.static_j[u]}};
  }
  json by_buffer = json::object();
  for (size_t b = 0; b < timing::kBuffers; ++b) by_buffer[timing::kBufferNames[b]] = e.buffer_j[b];
  json j = {{"total_j", e.total_j()},
            {"plugin_j", e.plugin_j()},
            {"by_level",
             {{"datapath_j", e.datapath_total_j()},
              {"sram_j", e.sram_j()},
              {"gsc_j", e.gsc_j},
              {"static_j", e.static_total_j()},
              {"l2_j", e.l2_j},
              {"dram_j", e.dram_j}}},
            {"by_unit", by_unit},
            {"by_buffer", by_buffer}};
  if (busy_s > 0) {
    j["plugin_power_w"] = (e.plugin_j() - e.static_total_j()) / busy_s + leak_w;
    j["paper_power_w"] = 8.11;
  }
  return j;
}

/// The plug-in's area and leakage per unit (power.hpp), beside the paper's 28.41 mm^2.
nlohmann::json area_json(const timing::PlugInArea& a) {
  using nlohmann::json;
  json units = json::object();
  for (const auto& u : a.units) {
    json bufs = json::array();
    for (const auto& [b, kb] : u.buffers) bufs.push_back({{"buffer", timing::kBufferNames[b]}, {"kb", kb}});
    units[timing::kUnitNames[u.kind]] = {
        {"instances", u.instances},
        {"adders", u.ops.add},
        {"multipliers", u.ops.mul},
        {"exp_units", u.ops.exp},
        {"dividers", u.ops.div},
        {"sram_macros", bufs},
        {"sram_kb", u.gsc_kb},
        {"logic_mm2_each", u.logic_mm2},
        {"sram_mm2_each", u.sram_mm2},
        {"leakage_w_each", u.leak_w},
        {"area_mm2", (u.logic_mm2 + u.sram_mm2) * u.instances},
        {"leakage_w", u.leak_w * u.instances}};
    if (u.kind != timing::kGsc) units[timing::kUnitNames[u.kind]].erase("sram_kb");
  }
  return {{"total_mm2", a.total_mm2}, {"logic_mm2", a.logic_mm2}, {"sram_mm2", a.sram_mm2},
          {"sram_kb", a.sram_kb},     {"leakage_w", a.leak_w},    {"paper_mm2", 28.41},
          {"units", units}};
}
}  // namespace

nlohmann::json Accelerator::report() const {
  using nlohmann::json;
  uint64_t total = 0;
  for (const auto& h : history_) total += h.cycles.total;
  const double secs = double(total) / (cfg_.clock.freq_mhz * 1e6);
  auto util = [&](uint64_t busy) { return total ? double(busy) / double(total) : 0.0; };
  json j;
  j["iterations"] = history_.size();
  j["cycles_total"] = total;
  j["modelled_seconds"] = secs;
  // Rendering Engines.
  json res = json::array();
  uint64_t lane_busy = 0, lane_total = 0, max_busy = 0, sum_busy = 0;
  for (const auto& r : re) {
    const auto& s = r->stats;
    lane_busy += s.lane_busy_cycles;
    lane_total += s.lane_total_cycles;
    max_busy = std::max(max_busy, s.busy_cycles);
    sum_busy += s.busy_cycles;
    json u = {{"busy_cycles", s.busy_cycles},
              {"utilisation", util(s.busy_cycles)},
              {"activity", activity_json(r->activity.totals(), clock)},
              {"subtiles", s.subtiles},
              {"fragments_visited", s.fragments_visited},
              {"fragments_blended", s.fragments_blended},
              {"bp_fragments", s.bp_fragments},
              {"rb_values_written", s.rb_values_written},
              {"rb_values_read", s.rb_values_read},
              {"rb_values_on_chip", s.rb_values_on_chip},
              {"pixel_passes", s.pixel_passes},
              {"fifo2d_bound_cycles", s.fifo2d_bound_cycles},
              {"memory_stall_cycles", s.memory_stall_cycles},
              {"port_wait_cycles", s.port_wait_cycles},
              {"merge_stall_cycles", s.merge_stall_cycles},
              {"atomics", r->bus.stats().atomics},
              {"grad_queue", fifo_json(*r->grads)}};
    u.update(traffic(r->bus));
    res.push_back(u);
  }
  const double mean_busy = re.empty() ? 0 : double(sum_busy) / double(re.size());
  j["re"] = res;
  const auto& im = imbalance_;
  j["workload_imbalance"] = {
      {"fragment_rule", cfg_.re.fragment_rule},
      {"lane_idle_fraction", lane_total ? 1.0 - double(lane_busy) / double(lane_total) : 0.0},
      {"re_load_spread", max_busy ? (double(max_busy) - mean_busy) / double(max_busy) : 0.0},
      // per-pixel forward work inside a subtile: mean coefficient of variation, mean max / mean
      {"pixel_work_cv", im.subtiles > 0 ? json(im.cv_sum / im.subtiles) : json(nullptr)},
      {"pixel_work_max_over_mean", im.subtiles > 0 ? json(im.max_over_mean_sum / im.subtiles) : json(nullptr)},
      // the forward phases without over with ideal heavy-light pairing (sampled iterations)
      {"wsu_factor_ideal", checks_.fwd_paired > 0 ? json(checks_.fwd_unpaired / checks_.fwd_paired) : json(nullptr)}};
  json ws = json::array();
  for (const auto& w : wsu)
    ws.push_back({{"dispatched", w->stats.dispatched},
                  {"tables_written", w->stats.tables_written},
                  {"subtiles_with_table", w->stats.served_table},
                  {"subtiles_default_pairing", w->stats.served_default},
                  {"activity", activity_json(w->activity.totals(), clock)},
                  {"job_queue", fifo_json(w->jobs)},
                  {"done_queue", fifo_json(w->done)},
                  {"transactions", 0},
                  {"bytes", 0}});
  j["wsu"] = ws;
  j["wsu_buffer"] = {{"capacity_tables", tables.capacity()},
                     {"table_bytes", PairingTables::table_bytes(cfg_.tile.subtile * cfg_.tile.subtile)},
                     {"tables_held", tables.tables()},
                     {"tables_written", tables.counters().tables_written},
                     {"tables_replaced", tables.counters().replaced},
                     {"served_table", tables.counters().served_table},
                     {"served_default", tables.counters().served_default}};
  json g = json::array();
  uint64_t grads_in = 0, merged = 0, adds = 0;
  for (const auto& u : gmu) {
    grads_in += u->stats.gradients_in;
    merged += u->stats.merged_out;
    adds += u->stats.merge_adds;
    g.push_back({{"busy_cycles", u->stats.busy_cycles},
                 {"utilisation", util(u->stats.busy_cycles)},
                 {"activity", activity_json(u->activity.totals(), clock)},
                 {"subtiles", u->stats.subtiles},
                 {"gradients_in", u->stats.gradients_in},
                 {"merged_out", u->stats.merged_out},
                 {"batches", u->stats.batches},
                 {"merge_adds", u->stats.merge_adds},
                 {"passed_through", u->stats.passed_through},
                 {"stall_cycles", u->stats.stall_cycles},
                 {"stage_queue", fifo_json(u->stage_queue)},
                 {"transactions", 0},
                 {"bytes", 0}});
  }
  j["gmu"] = g;
  uint64_t atomics = 0;
  for (const auto& r : re) atomics += r->bus.stats().atomics;
  const bool gmu_on = params_ ? params_->merge.gmu : cfg_.tech.gmu;  // the TECH register's switch
  j["gradient_merging"] = {{"mode", gmu_on ? "gmu" : "atomics"},
                           {"gradients", gmu_on ? grads_in : atomics},
                           {"merged_outputs", merged},
                           {"atomic_ops", atomics},
                           {"conflict_stalls_avoided", adds}};
  {
    const auto& s = stage->stats;
    json sb = {{"capacity_entries", stage->capacity()},
               {"accumulations", s.accumulations},
               {"completions", s.completions},
               {"spills", s.spills},
               {"refills", s.refills},
               {"max_occupancy", s.max_occupancy},
               {"mean_occupancy", s.tiles ? double(s.occupancy_sum) / double(s.tiles) : 0.0},
               {"batches", s.batches},
               {"stall_cycles", s.stall_cycles},
               {"refill_wait_cycles", s.refill_wait_cycles},
               {"port_wait_cycles", s.port_wait_cycles},
               {"busy_cycles", s.busy_cycles},
               {"utilisation", util(s.busy_cycles)},
               {"activity", activity_json(stage->activity.totals(), clock)}};
    sb.update(traffic(stage->bus));
    j["stage_buffer"] = sb;
  }
  json pes = json::array();
  for (size_t i = 0; i < pe.size(); ++i) {
    const auto& p = *pe[i];
    json u = {{"busy_cycles", p.stats.busy_cycles},
              {"utilisation", util(p.stats.busy_cycles)},
              {"activity", activity_json(p.activity.totals(), clock)},
              {"batches", p.stats.batches},
              {"gaussians", p.stats.gaussians},
              {"extra_passes", p.stats.extra_passes},
              {"memory_stall_cycles", p.stats.memory_stall_cycles},
              {"queue", fifo_json(*stage->to_pe[i])}};
    u.update(traffic(p.bus));
    pes.push_back(u);
  }
  j["pe"] = pes;
  j["merging_tree"] = {{"partials", tree->stats.partials},
                       {"reductions", tree->stats.reductions},
                       {"activity", activity_json(tree->activity.totals(), clock)},
                       {"queue", fifo_json(tree->in)},
                       {"transactions", 0},
                       {"bytes", 0}};
  {
    json pu = {{"updates", pose->stats.updates},
               {"converged_frames", pose->stats.converged_frames},
               {"activity", activity_json(pose->activity.totals(), clock)},
               {"loads", pose->stats.loads},
               {"stores", pose->stats.stores}};
    pu.update(traffic(pose->bus));
    j["pose_unit"] = pu;
  }
  const auto& gs = gsc.stats();
  j["gaussian_sharing_cache"] = {{"hit_rate", gs.total.hit_rate()},
                                 {"line_hits", gs.total.line_hits},
                                 {"line_misses", gs.total.line_misses},
                                 {"requests", gs.total.accesses},
                                 {"gathers", gs.gathers},
                                 {"gather_pieces", gs.gather_pieces},
                                 {"memo_lines", gs.memo_lines},
                                 {"sample", gs.sample},
                                 {"fill_bytes", gs.fill_bytes},
                                 {"writeback_bytes", gs.writeback_bytes},
                                 {"atomics_forwarded", gs.atomics_forwarded},
                                 {"port_wait_ns", gs.port_wait.to_seconds() * 1e9},
                                 {"port_busy_ns", gs.port_busy.to_seconds() * 1e9},
                                 {"port_utilisation", gsc.port_utilisation(sc_core::sc_time_stamp())},
                                 {"queue", {{"requests", gsc.queue_stats().requests},
                                            {"waited", gsc.queue_stats().waited},
                                            {"max_depth", gsc.queue_stats().max_depth}}}};
  j["energy"] = energy_json(energy_total_, secs, area_.leak_w);
  {
    // The actions the energy is charged on (energy.hpp), up to the last charge (the end of the
    // last frame): per unit kind, and in the memory system.
    json acts = json::object();
    const auto& a = actions_seen_;
    for (size_t u = 0; u < timing::kUnitKinds; ++u) {
      json sram = json::object();
      for (size_t b = 0; b < timing::kBuffers; ++b)
        if (a[u].sram[b].read_bytes || a[u].sram[b].write_bytes)
          sram[timing::kBufferNames[b]] = {{"read_bytes", a[u].sram[b].read_bytes}, {"write_bytes", a[u].sram[b].write_bytes}};
      acts[timing::kUnitNames[u]] = {{"add", a[u].ops.add}, {"mul", a[u].ops.mul}, {"exp", a[u].ops.exp},
                                     {"div", a[u].ops.div}, {"sram", sram}};
    }
    const auto& m = mem_seen_;
    acts["memory"] = {{"gsc_line_accesses", m.gsc_line_accesses}, {"gsc_fills", m.gsc_fills},
                      {"gsc_writebacks", m.gsc_writebacks},       {"l2_line_accesses", m.l2_line_accesses},
                      {"l2_fills", m.l2_fills},                   {"l2_writebacks", m.l2_writebacks},
                      {"l2_atomics", m.l2_atomics},               {"dram_read_bursts", m.dram_read_bursts},
                      {"dram_write_bursts", m.dram_write_bursts}, {"dram_activates", m.dram_activates},
                      {"l2_bytes", m.l2_bytes},                   {"dram_bytes", m.dram_bytes}};
    j["actions"] = acts;
    j["buffer_macro_kb"] = json::object();
    for (size_t b = 0; b < timing::kBuffers; ++b) j["buffer_macro_kb"][timing::kBufferNames[b]] = area_.buffer_macro_kb[b];
  }
  j["energy"]["last_iteration"] = energy_json(last_energy_, 0, 0);
  j["area"] = area_json(area_);
  {
    const auto& c = checks_;
    auto ratio = [](double a, double b) { return b > 0 ? nlohmann::json(a / b) : nlohmann::json(nullptr); };
    auto reduction = [](uint64_t a, uint64_t b) {
      return b ? nlohmann::json(1.0 - double(a) / double(b)) : nlohmann::json(nullptr);
    };
    j["cross_checks"] = {
        {"iterations", c.iterations},
        {"sampled_iterations", c.sampled},
        {"sample_every", cfg_.sim.cross_check_every},
        {"analytic_rendering_cycles", c.analytic_cycles},
        {"modelled_re_cycles", c.unit_re_cycles},
        {"modelled_over_analytic", ratio(double(c.unit_re_cycles), c.analytic_cycles)},
        {"merge_gmu_latency_cycles", c.gmu_latency},
        {"merge_atomic_latency_cycles", c.atomic_latency},
        {"merge_latency_reduction", reduction(c.gmu_latency, c.atomic_latency)}};
  }
  return j;
}

}  // namespace rtgs::modules

// Per-unit statistics of the accelerator as JSON (metrics defined in docs/units.md).
#include <algorithm>

#include "rtgs/modules/accelerator.hpp"
#include "rtgs/timing/iteration_model.hpp"

namespace rtgs::modules {

nlohmann::json Accelerator::report() const {
  using nlohmann::json;
  uint64_t total = 0, re_span = 0;
  for (const auto& h : history_) {
    total += h.cycles.total;
    re_span += h.cycles.re;
  }
  const double secs = double(total) / (cfg_.clock.freq_mhz * 1e6);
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
    res.push_back({{"busy_cycles", s.busy_cycles},
                   {"idle_cycles", total > s.busy_cycles ? total - s.busy_cycles : 0},
                   {"utilisation", total ? double(s.busy_cycles) / double(total) : 0.0},
                   {"subtiles", s.subtiles},
                   {"fragments_visited", s.fragments_visited},
                   {"fragments_blended", s.fragments_blended},
                   {"bp_fragments", s.bp_fragments},
                   {"rb_buffer_accesses", s.rb_chunk_writes + s.rb_chunk_reads},
                   {"bytes", r->bus.stats().bytes_read + r->bus.stats().bytes_written}});
  }
  const double mean_busy = re.empty() ? 0 : double(sum_busy) / double(re.size());
  j["re"] = res;
  j["workload_imbalance"] = {
      {"lane_idle_fraction", lane_total ? 1.0 - double(lane_busy) / double(lane_total) : 0.0},
      {"re_load_spread", max_busy ? (double(max_busy) - mean_busy) / double(max_busy) : 0.0}};
  json w = json::object();
  if (!wsu.empty())
    w = {{"tables_written", wsu[0]->stats.tables_written},
         {"subtiles_with_table", wsu[0]->stats.subtiles_with_table},
         {"subtiles_default_pairing", wsu[0]->stats.subtiles_default}};
  j["wsu"] = w;
  json g = json::array();
  for (const auto& u : gmu) g.push_back({{"busy_cycles", u->stats.busy_cycles}});
  j["gmu"] = g;
  if (!gmu.empty())
    j["gradient_merging"] = {{"mode", cfg_.tech.gmu ? "gmu" : "atomics"},
                             {"gradients", gmu[0]->stats.gradients_in},
                             {"merged_outputs", gmu[0]->stats.merged_out},
                             {"atomic_ops", gmu[0]->stats.atomic_ops},
                             {"conflict_stalls_avoided", gmu[0]->stats.conflict_stalls_avoided}};
  j["stage_buffer"] = {{"capacity_entries", stage->capacity()},
                       {"accumulations", stage->stats.accumulations},
                       {"evictions", stage->stats.evictions},
                       {"spills", stage->stats.spills},
                       {"refills", stage->stats.refills},
                       {"max_occupancy", stage->stats.max_occupancy}};
  json pes = json::array();
  for (const auto& p : pe)
    pes.push_back({{"busy_cycles", p->stats.busy_cycles},
                   {"utilisation", total ? double(p->stats.busy_cycles) / double(total) : 0.0},
                   {"batches", p->stats.batches},
                   {"gaussians", p->stats.gaussians},
                   {"bytes", p->bus.stats().bytes_read + p->bus.stats().bytes_written}});
  j["pe"] = pes;
  j["pose_unit"] = {{"updates", pose->stats.updates},
                    {"converged_frames", pose->stats.converged_frames},
                    {"busy_cycles", pose->stats.busy_cycles},
                    {"bytes", pose->bus.stats().bytes_read + pose->bus.stats().bytes_written}};
  const auto& gs = gsc.stats();
  j["gaussian_sharing_cache"] = {{"hit_rate", gs.total.hit_rate()},
                                 {"line_hits", gs.total.line_hits},
                                 {"line_misses", gs.total.line_misses},
                                 {"fill_bytes", gs.fill_bytes},
                                 {"writeback_bytes", gs.writeback_bytes}};
  j["energy"] = {{"total_j", energy_j_},
                 {"dram_j", dram_j_},
                 {"average_power_w", secs > 0 ? energy_j_ / secs : 0.0},
                 {"paper_power_w", 8.11},
                 {"last_iteration",
                  {{"re_j", last_energy_.re_j},
                   {"gmu_j", last_energy_.gmu_j},
                   {"stage_j", last_energy_.stage_j},
                   {"pe_j", last_energy_.pe_j},
                   {"pose_j", last_energy_.pose_j},
                   {"l2_atomic_j", last_energy_.l2_atomic_j},
                   {"dram_j", last_energy_.dram_j},
                   {"static_j", last_energy_.static_j},
                   {"total_j", last_energy_.total_j}}}};
  {
    const auto& c = checks_;
    auto ratio = [](double a, double b) { return b > 0 ? nlohmann::json(a / b) : nlohmann::json(nullptr); };
    j["cross_checks"] = {
        {"iterations", c.iterations},
        {"analytic_rendering_cycles", c.analytic_cycles},
        {"modelled_re_cycles", c.modelled_re_cycles},
        {"modelled_over_analytic", ratio(double(c.modelled_re_cycles), c.analytic_cycles)},
        {"merge_gmu_service_cycles", c.gmu_service},
        {"merge_atomic_service_cycles", c.atomic_service},
        {"merge_service_reduction",
         c.atomic_service ? nlohmann::json(1.0 - double(c.gmu_service) / double(c.atomic_service)) : nlohmann::json(nullptr)},
        {"merge_gmu_exposed_cycles", c.gmu_exposed},
        {"merge_atomic_exposed_cycles", c.atomic_exposed},
        {"merge_exposed_reduction", c.atomic_exposed ? nlohmann::json(1.0 - double(c.gmu_exposed) / double(c.atomic_exposed))
                                                     : nlohmann::json(nullptr)}};
  }
  (void)re_span;
  return j;
}

}  // namespace rtgs::modules

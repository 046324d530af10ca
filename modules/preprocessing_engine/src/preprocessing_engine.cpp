// Preprocessing Engine thread (see preprocessing_engine.hpp).
#include "rtgs/modules/preprocessing_engine.hpp"

#include <algorithm>

#include "rtgs/platform/sim_stats.hpp"

namespace rtgs::modules {

using sc_core::sc_time;

PreprocessingEngine::PreprocessingEngine(sc_core::sc_module_name name, int index, UnitContext& ctx)
    : sc_module(name), bus(std::string(this->name()), platform::kInitRtgs, 100 + index), index_(index), ctx_(ctx) {
  bus.set_auto_sync(false);
  SC_THREAD(thread);
}

void PreprocessingEngine::array_pieces(const std::vector<uint64_t>& arrays, const std::vector<uint32_t>& ids) {
  const UnitAddresses& a = ctx_.work->addr;
  pieces_.clear();
  const uint64_t base = arrays.empty() ? 0 : arrays[0];
  for (size_t g = 0; g < arrays.size(); ++g) {
    const uint32_t e = a.store_elem_bytes[g];
    if (e == 0) continue;
    for (uint32_t id : ids) pieces_.push_back({arrays[g] - base + uint64_t(id) * e, e});
  }
}

void PreprocessingEngine::thread() {
  bool first = true;
  for (;;) {
    PeBatch b = in->read();
    if (b.end) {
      tree->write(PosePartial{0, true});
      first = true;
      continue;
    }
    const IterationWork& w = *ctx_.work;
    const timing::PeParams& pp = w.params->pe;
    const UnitAddresses& a = w.addr;
    if (b.ready > sc_core::sc_time_stamp()) platform::sim_wait(b.ready - sc_core::sc_time_stamp());  // its gradients complete
    traced_busy = 1;
    const sc_time start = sc_core::sc_time_stamp();
    int64_t cyc = pp.per_batch_cycles + (w.adam_step ? pp.adam_cycles : 0);
    if (first) cyc += pp.fill_cycles;  // the pipeline fills once per iteration
    first = false;
    // The batch's 3D Gaussians (and, atomic baseline, their merged 2D gradients from the L2).
    const uint64_t base = a.store_arrays.empty() ? 0 : a.store_arrays[0];
    array_pieces(a.store_arrays, b.ids);
    bus.gather(tlm::TLM_READ_COMMAND, base, pieces_);
    sc_time data = bus.take_local_time();
    if (w.adam_step && !a.opt_m_arrays.empty()) {  // their Adam moments (optimiser block)
      for (const auto* arrays : {&a.opt_m_arrays, &a.opt_v_arrays}) {
        array_pieces(*arrays, b.ids);
        bus.gather(tlm::TLM_READ_COMMAND, arrays->front(), pieces_);
        data = std::max(data, bus.take_local_time());
      }
    }
    if (!w.params->merge.gmu) {
      pieces_.clear();
      for (uint32_t id : b.ids) pieces_.push_back({uint64_t(id) * a.grad_record_bytes, a.grad_record_bytes});
      bus.gather(tlm::TLM_READ_COMMAND, a.grad_records, pieces_);
      data = std::max(data, bus.take_local_time());
    }
    if (w.adam_step) {  // the updated Gaussians (and moments) back (posted)
      array_pieces(a.store_arrays, b.ids);
      bus.gather(tlm::TLM_WRITE_COMMAND, base, pieces_);
      bus.take_local_time();
      for (const auto* arrays : {&a.opt_m_arrays, &a.opt_v_arrays}) {
        if (arrays->empty()) continue;
        array_pieces(*arrays, b.ids);
        bus.gather(tlm::TLM_WRITE_COMMAND, arrays->front(), pieces_);
        bus.take_local_time();
      }
    }
    if (w.scores) {  // one pruning score per Gaussian for the SMs (posted)
      pieces_.clear();
      for (uint32_t id : b.ids) pieces_.push_back({uint64_t(id) * 4, 4});
      bus.gather(tlm::TLM_WRITE_COMMAND, a.scores, pieces_);
      bus.take_local_time();
    }
    sc_time t = ctx_.cycles(cyc);
    const sc_time need = data + ctx_.cycles(pp.per_batch_cycles);
    if (need > t) {
      stats.memory_stall_cycles += uint64_t(ctx_.to_cycles(need - t));
      t = need;
    }
    platform::sim_wait(t);
    // Operation counts (energy.hpp): preprocessing BP, then Adam (mapping step) or pose gradient.
    const uint64_t n = b.ids.size();
    const timing::OpTable& o = w.params->ops;
    auto& e = ctx_.energy.pe;
    e.add_ops(n, o.pe_preprocess.add, o.pe_preprocess.mul, o.pe_preprocess.exp, o.pe_preprocess.div);
    if (w.adam_step) e.add_ops(n, o.pe_adam.add, o.pe_adam.mul, o.pe_adam.exp, o.pe_adam.div);
    if (w.pose_needed) e.add_ops(n, o.pe_pose.add, o.pe_pose.mul, o.pe_pose.exp, o.pe_pose.div);
    e.sram_read += n * o.pe_sram_read;
    e.sram_write += n * o.pe_sram_write;
    ++stats.batches;
    stats.gaussians += n;
    stats.busy_cycles += uint64_t(ctx_.to_cycles(sc_core::sc_time_stamp() - start));
    traced_batches = uint32_t(stats.batches);
    ctx_.pe_end = std::max(ctx_.pe_end, sc_core::sc_time_stamp());
    traced_busy = 0;
    if (w.pose_needed) tree->write(PosePartial{uint32_t(n), false});
  }
}

}  // namespace rtgs::modules

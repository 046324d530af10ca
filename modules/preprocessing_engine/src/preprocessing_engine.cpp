// Preprocessing Engine thread (see preprocessing_engine.hpp).
#include "rtgs/modules/preprocessing_engine.hpp"

#include <algorithm>

#include "rtgs/golden/types.hpp"
#include "rtgs/platform/sim_stats.hpp"

namespace rtgs::modules {

using sc_core::sc_time;

PreprocessingEngine::PreprocessingEngine(sc_core::sc_module_name name, int index, const IterationBoard& board,
                                         const Clock& clock, Buffers buffers)
    : sc_module(name),
      bus(std::string(this->name()), platform::kInitRtgs, 100 + index),
      buf_(buffers),
      index_(index),
      board_(board),
      clock_(clock) {
  bus.set_auto_sync(false);
  tl_ = platform::TrackRef("RTGS accelerator", "PE " + std::to_string(index), 500 + index);
  SC_THREAD(thread);
}

void PreprocessingEngine::batch_pieces(const uint32_t* ids, size_t n_ids, bool mapping, bool moments) {
  // The ids' elements of the parameter arrays the step needs and, with `moments`, of the first
  // and second moments (laid out as the store): one gather over all three regions. The pose
  // gradient needs position, scale, rotation (and the view-dependent colour, f_rest).
  const UnitAddresses& a = board_.work->addr;
  auto needed = [&](size_t g) {
    const auto grp = golden::kAllGroups[g];
    return mapping || grp == golden::ParamGroup::xyz || grp == golden::ParamGroup::scaling ||
           grp == golden::ParamGroup::rotation || grp == golden::ParamGroup::f_rest;
  };
  const std::vector<uint64_t>* regions[3] = {&a.store_arrays, &a.opt_m_arrays, &a.opt_v_arrays};
  const int nreg = moments && !a.opt_m_arrays.empty() ? 3 : 1;
  base_ = a.store_arrays[0];
  for (int r = 1; r < nreg; ++r) base_ = std::min(base_, regions[r]->front());
  pieces_sum_ = platform::GatherSummary{};
  uint32_t max_id = 0;
  for (size_t i = 0; i < n_ids; ++i) max_id = std::max(max_id, ids[i]);
  size_t arrays_used = 0;
  for (int r = 0; r < nreg; ++r)
    for (size_t g = 0; g < regions[r]->size(); ++g) arrays_used += a.store_elem_bytes[g] != 0 && needed(g);
  // Written by index (the fields one by one): no capacity test and no temporary per piece.
  pieces_.resize(arrays_used * n_ids);
  platform::GatherPiece* out = pieces_.data();
  for (int r = 0; r < nreg; ++r) {
    const std::vector<uint64_t>& arrays = *regions[r];
    for (size_t g = 0; g < arrays.size(); ++g) {
      const uint32_t e = a.store_elem_bytes[g];
      if (e == 0 || !needed(g)) continue;
      const uint64_t off = arrays[g] - base_;
      for (size_t i = 0; i < n_ids; ++i) {
        out->offset = off + uint64_t(ids[i]) * e;
        out->len = e;
        ++out;
      }
      if (n_ids > 0) {  // the summary without a second pass: n pieces of e bytes, the last at max_id
        pieces_sum_.bytes += uint64_t(n_ids) * e;
        pieces_sum_.extent = std::max<uint64_t>(pieces_sum_.extent, off + uint64_t(max_id) * e + e);
      }
    }
  }
}

void PreprocessingEngine::thread() {
  bool first = true;
  for (;;) {
    PeBatch b = in->read(&activity);
    if (b.end) {
      tl_batch_.flush(tl_);
      tree->write(PosePartial{uint32_t(index_), 0, true}, &activity);
      first = true;
      continue;
    }
    const IterationWork& w = *board_.work;
    const timing::PeParams& pp = w.params->pe;
    const UnitAddresses& a = w.addr;
    traced_busy = true;
    const sc_time start = sc_core::sc_time_stamp();
    const size_t n_ids = b.ids.size();
    // Bytes per Gaussian in the 3D buffer (its parameters the step needs) and in the output
    // buffer (its 3D gradients, or in tracking its pose gradient and score): the batch runs in
    // as many passes as its larger share needs.
    batch_pieces(b.ids.data(), n_ids, w.mapping, /*moments=*/false);
    const uint64_t in_bytes = n_ids ? pieces_sum_.bytes / n_ids : 0;
    const uint64_t out_bytes = w.mapping ? in_bytes : 24 + (w.scores ? 4 : 0);
    const uint64_t per_pass = std::max<uint64_t>(1, std::min(in_bytes ? buf_.buffer3d_bytes / in_bytes : n_ids,
                                                             out_bytes ? buf_.output_bytes / out_bytes : n_ids));
    const size_t passes = n_ids ? size_t((n_ids + per_pass - 1) / per_pass) : 1;
    stats.extra_passes += passes - 1;
    // Each pass: its Gaussians' data fetched (in mapping with their Adam moments; in the atomic
    // baseline their merged 2D gradients from the L2), its cycles, its write-backs (posted). A
    // pass's data are fetched when the previous pass has used the buffer. The requests are split
    // transactions served by the cache's own process; a pass waits for its data.
    activity.set(Activity::kBusy);
    sc_time compute_total;  // the batch's compute (busy) time
    uint64_t bytes_total = 0;
    for (size_t k = 0; k < passes; ++k) {
      const size_t lo = k * per_pass, hi = std::min(n_ids, lo + per_pass);
      const timing::Cycles cyc = timing::pe_batch_cycles(pp, w.adam_step, first && k == 0);  // (the fill: once per iteration)
      batch_pieces(b.ids.data() + lo, hi - lo, w.mapping, w.adam_step);
      bytes_total += pieces_sum_.bytes;
      // (reads: pieces_ stays as it is until await() has their answers, so it is not copied)
      bus.post(tlm::TLM_READ_COMMAND, base_, pieces_.data(), pieces_.size(), /*need=*/true, /*persistent=*/true, nullptr,
               &pieces_sum_);
      if (!w.params->merge.gmu) {
        grad_pieces_.clear();
        for (size_t i = lo; i < hi; ++i) platform::push_piece(grad_pieces_, uint64_t(b.ids[i]) * a.grad_record_bytes, a.grad_record_bytes);
        bus.post(tlm::TLM_READ_COMMAND, a.grad_records, grad_pieces_.data(), grad_pieces_.size(), /*need=*/true,
                 /*persistent=*/true);
      }
      const sc_time compute = clock_.cycles(cyc);
      bus.await(compute, clock_.cycles(pp.per_batch_cycles));  // the pass's end
      if (w.adam_step)  // the updated Gaussians (and moments) back: the same pieces (posted)
        bus.post(tlm::TLM_WRITE_COMMAND, base_, pieces_.data(), pieces_.size(), /*need=*/false, false, nullptr, &pieces_sum_);
      if (w.scores) {  // one pruning score per Gaussian for the SMs (posted)
        grad_pieces_.clear();
        for (size_t i = lo; i < hi; ++i) platform::push_piece(grad_pieces_, uint64_t(b.ids[i]) * 4, 4);
        bus.post(tlm::TLM_WRITE_COMMAND, a.scores, grad_pieces_, /*need=*/false);
      }
      compute_total += compute;
    }
    first = false;
    const sc_time end = sc_core::sc_time_stamp();
    if (end - start > compute_total) {
      activity.set_at(Activity::kMemory, start + compute_total);
      stats.memory_stall_cycles += uint64_t(clock_.to_cycles(end - start - compute_total));
    }
    activity.set(Activity::kInput);
    // Operation counts (energy.hpp): preprocessing BP, then Adam (mapping step) or pose gradient.
    const uint64_t n = b.ids.size();
    const timing::OpTable& o = w.params->ops;
    actions.ops.add_ops(n, o.pe_preprocess.add, o.pe_preprocess.mul, o.pe_preprocess.exp, o.pe_preprocess.div);
    if (w.adam_step) actions.ops.add_ops(n, o.pe_adam.add, o.pe_adam.mul, o.pe_adam.exp, o.pe_adam.div);
    if (w.pose_needed) actions.ops.add_ops(n, o.pe_pose.add, o.pe_pose.mul, o.pe_pose.exp, o.pe_pose.div);
    // The batch's 3D data through the 3D buffer (in, then to the pipeline); its gradients (or,
    // in a mapping step, the updated parameters) through the output buffer.
    actions.write(timing::kBuffer3d, bytes_total);
    actions.read(timing::kBuffer3d, bytes_total);
    actions.write(timing::kOutputBuffer, n * out_bytes);
    actions.read(timing::kOutputBuffer, n * out_bytes);
    ++stats.batches;
    stats.gaussians += n;
    if (platform::Timeline* tl = platform::timeline_recording())
      tl_batch_.add(*tl, tl_, w.adam_step ? "batches (BP + Adam)" : "batches (BP)", start, sc_core::sc_time_stamp(),
                    int64_t(stats.batches));
    stats.busy_cycles += uint64_t(clock_.to_cycles(compute_total));
    traced_batches = uint32_t(stats.batches);
    last_done = sc_core::sc_time_stamp();
    traced_busy = false;
    if (w.pose_needed) tree->write(PosePartial{uint32_t(index_), uint32_t(n), false}, &activity);
  }
}

}  // namespace rtgs::modules

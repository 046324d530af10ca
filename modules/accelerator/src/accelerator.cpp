#include "rtgs/modules/accelerator.hpp"

#include <cmath>

#include <fmt/format.h>

#include "rtgs/common/host_profile.hpp"
#include "rtgs/common/log.hpp"
#include "rtgs/golden/se3.hpp"
#include "rtgs/timing/iteration_model.hpp"

namespace rtgs::modules {

Accelerator::Accelerator(sc_core::sc_module_name name, const Config& cfg)
    : sc_module(name), gsc("gsc", platform::Cache::gcache_params(cfg)), cfg_(cfg) {
  for (int i = 0; i < cfg.re.count; ++i) re.push_back(std::make_unique<RenderingEngine>(fmt::format("re{}", i).c_str(), i));
  for (int i = 0; i < cfg.wsu.count; ++i) wsu.push_back(std::make_unique<WorkloadSchedulingUnit>(fmt::format("wsu{}", i).c_str()));
  for (int i = 0; i < cfg.gmu.count; ++i) gmu.push_back(std::make_unique<GradientMergingUnit>(fmt::format("gmu{}", i).c_str(), i));
  stage = std::make_unique<StageBuffer>("stage", uint64_t(cfg.stage.size_kb) * 1024 / uint64_t(cfg.stage.entry_bytes));
  for (int i = 0; i < cfg.pe.count; ++i) pe.push_back(std::make_unique<PreprocessingEngine>(fmt::format("pe{}", i).c_str(), i));
  pose = std::make_unique<PoseUnit>("pose");
  // Every unit reaches memory through the Gaussian Sharing Cache.
  for (auto& r : re) r->bus.socket.bind(gsc.socket);
  stage->bus.socket.bind(gsc.socket);
  for (auto& p : pe) p->bus.socket.bind(gsc.socket);
  pose->bus.socket.bind(gsc.socket);
  wsu_state_ = std::make_unique<timing::Wsu>(timing::TimingParams::from_config(cfg).wsu);
  for (auto& r : re) r->bus.set_auto_sync(false);
  for (auto& p : pe) p->bus.set_auto_sync(false);
  stage->bus.set_auto_sync(false);
  pose->bus.set_auto_sync(false);
  rs_.tile = cfg.tile.size;
  rs_.subtile = cfg.tile.subtile;
  rs_.threads = cfg.sim.threads;
}

Accelerator::~Accelerator() = default;

void Accelerator::begin_frame(const FrameDescriptor& d, platform::BusMaster&) {
  pose->bus.read(d.pose_addr, &pose_block_, sizeof pose_block_);
  if (pose_block_.magic != firmware::kPoseMagic)
    throw std::runtime_error(fmt::format("no pose block at 0x{:x} (bad magic)", d.pose_addr));
  track_ = golden::TrackingState<float>::start(firmware::pose_matrix(pose_block_), cfg_.slam.lr_trans,
                                              cfg_.slam.lr_rot, cfg_.slam.lr_exposure);
  track_.exp_a = pose_block_.exp_a;
  track_.exp_b = pose_block_.exp_b;
  {
    RTGS_HOST_SCOPE("tlm.unit_transfers");
    firmware::read_observation_into(re[0]->bus, d.image_addr, d.image_size, obs_);  // reusing the buffers
  }
  for (auto& w : wsu) w->reset();
  wsu_state_->reset();
  frame_seq_ = d.seq;
  frame_open_ = true;
}

void Accelerator::compute_gradients(const FrameDescriptor& d, unsigned iteration, platform::BusMaster& bus) {
  if (timing_job_.pending()) {  // left by an iteration that failed: wait and drop
    try {
      timing_job_.wait();
    } catch (...) {
    }
  }
  if (d.render_only) return render_frame(d, bus);
  if (!frame_open_ || d.seq != frame_seq_ || iteration == 0) begin_frame(d, bus);
  // Inputs: the SMs' projected + sorted Gaussians (Gaussian Sharing Cache), the 3D store (PEs).
  {
    RTGS_HOST_SCOPE("tlm.unit_transfers");
    firmware::read_projected_into(re[0]->bus, d.gauss_addr, block_, rs_.threads);  // reusing the buffers
    firmware::load_store_into(pe[0]->bus, block_.store_addr, map_, rs_.threads);
  }
  const auto& cam = block_.cam;
  if (cam.width != obs_.color.w || cam.height != obs_.color.h)
    throw std::runtime_error(fmt::format("projected block is {}x{} but the observation is {}x{}", cam.width,
                                         cam.height, obs_.color.w, obs_.color.h));
  if (block_.proj.radius.size() != map_.size())
    throw std::runtime_error("projected block and Gaussian store disagree on the Gaussian count");

  // Steps 3-4 on the Rendering Engines (arithmetic: golden library, hardware order).
  HostTimer host_re("re.functional");
  golden::forward_into(block_.proj, block_.bins, cam, rs_, fwd_);  // reuses the buffers
  // The iteration's cycle models depend only on the forward pass (fragment counts, tile lists):
  // with two or more host threads, their input is built now (parallel) and the models proper
  // run as the host pool's background job: one worker runs them while the RE backward pass
  // and the PEs' work go on without it (it joins them once done), so the serial models and the
  // parallel arithmetic share the host threads; no SystemC calls there. finish_iteration()
  // collects them.
  const bool overlap = rs_.threads >= 2;
  if (overlap) {
    host_re.stop();
    iteration_workload(d, rs_.threads);
    timing_job_.run([this, d] { model_iteration(d); });
    host_re.start();
  }
  if (!d.keyframe) {
    golden::TrackingLossConfig lc;
    lc.alpha = cfg_.slam.alpha;
    lc.rgb_boundary_threshold = cfg_.slam.rgb_boundary_threshold;
    loss_ = golden::tracking_loss(fwd_.color, fwd_.depth, fwd_.opacity, obs_.color, obs_.depth, obs_.edge,
                                  track_.exp_a, track_.exp_b, lc);
  } else {
    golden::MappingLossConfig mc;
    mc.alpha = cfg_.slam.alpha;
    mc.rgb_boundary_threshold = cfg_.slam.rgb_boundary_threshold;
    loss_ = d.init_loss ? golden::mapping_loss_init(fwd_.color, fwd_.depth, obs_.color, obs_.depth, mc)
                        : golden::mapping_loss(fwd_.color, fwd_.depth, obs_.color, obs_.depth, track_.exp_a,
                                               track_.exp_b, mc);
  }
  golden::backward_into(block_.proj, block_.bins, fwd_, cam, loss_.d_color, loss_.d_depth, rs_, g2_);
  host_re.stop();

  // Step 5 on the Preprocessing Engines: for the Gaussians the SMs rendered (radius > 0 in the
  // block), recompute from the 3D store the projection intermediates Step 5 needs (3D
  // covariance, SH clamp, opacity) as they go, then 2D -> 3D and pose gradients.
  HostTimer host_pe("pe.functional");
  golden::RasterSettings rs = rs_;
  rs.dilation = block_.dilation;  // the SMs' projection settings (scaled when downsampled)
  const bool scores = !d.keyframe && d.prune_scores;
  grads_ = golden::preprocess_backward_recompute(map_, cam, block_.proj.radius, g2_, rs,
                                                 /*want_param_grads=*/d.keyframe,
                                                 /*want_pose=*/!d.keyframe || d.pose_grad,
                                                 /*want_per_gaussian=*/scores);
  // Pruning scores for the SMs: |dL/dmu| + lambda |dL/dSigma| (RTGS adaptive pruning), when the
  // frame prunes (FRAME_FLAGS bit 5 clear; a frame that does not prune sets it: nothing reads them).
  if (scores) {
    std::vector<float> score(map_.size());
    for (size_t i = 0; i < score.size(); ++i)
      score[i] = grads_.mean3d_grad_norm[i] + float(cfg_.algo.prune_lambda) * grads_.cov3d_grad_norm[i];
    host_pe.stop();
    if (uint64_t(score.size()) * 4 > d.grad_size)
      throw std::runtime_error(fmt::format("gradient buffer of {} bytes cannot hold {} pruning scores", d.grad_size,
                                           score.size()));
    RTGS_HOST_SCOPE("tlm.unit_transfers");
    if (!score.empty()) pe[0]->bus.write(d.grad_addr, score.data(), score.size() * 4);
  }
  host_pe.stop();

  IterationRecord rec;
  rec.iteration = iteration;
  rec.keyframe = d.keyframe;
  rec.loss = double(loss_.loss);
  rec.pose_grad = grads_.pose;
  rec.d_a = loss_.d_a;
  rec.d_b = loss_.d_b;
  finish_iteration(d, bus, rec);
}

void Accelerator::finish_iteration(const FrameDescriptor& d, platform::BusMaster& bus, IterationRecord& rec) {
  rec.frame = d.frame_id;
  for (uint32_t v : fwd_.visited) rec.fragments_visited += v;
  for (uint32_t v : fwd_.blended) rec.fragments_blended += v;
  rec.intersections = block_.bins.num_intersections();
  if (timing_job_.pending()) {
    {
      RTGS_HOST_SCOPE("timing.wait");
      timing_job_.wait();  // rethrows what the models threw
    }
    rec.cycles = apply_iteration_timing(d);
  } else {
    rec.cycles = iteration_timing(d);
  }
  fragments_total_ += rec.fragments_visited;
  advance_iteration(bus, rec);
  totals_.re += rec.cycles.re;
  totals_.gmu += rec.cycles.gmu;
  totals_.pe += rec.cycles.pe;
  totals_.pose += rec.cycles.pose;
  totals_.memory += rec.cycles.memory;
  totals_.fragments += rec.fragments_visited;
  history_.push_back(rec);
}

void Accelerator::render_frame(const FrameDescriptor& d, platform::BusMaster& bus) {
  {
    RTGS_HOST_SCOPE("tlm.unit_transfers");
    firmware::read_projected_into(re[0]->bus, d.gauss_addr, block_, rs_.threads);
  }
  const auto& cam = block_.cam;
  {
    RTGS_HOST_SCOPE("re.functional");
    golden::forward_into(block_.proj, block_.bins, cam, rs_, fwd_);
  }
  const uint64_t px = uint64_t(cam.width) * uint64_t(cam.height);
  if (px * 16 > d.grad_size)
    throw std::runtime_error(fmt::format("gradient buffer of {} bytes cannot hold a {}x{} colour + depth image",
                                         d.grad_size, cam.width, cam.height));
  re[0]->bus.write(d.grad_addr, fwd_.color.data.data(), px * 12);
  re[0]->bus.write(d.grad_addr + px * 12, fwd_.depth.data.data(), px * 4);
  IterationRecord rec;
  finish_iteration(d, bus, rec);
}

void Accelerator::advance_iteration(platform::BusMaster& bus, IterationRecord& rec) {
  // The units' memory traffic overlaps their compute: the iteration lasts the longer of the
  // modelled compute and the slowest unit's memory time.
  const double cyc_ns = 1e3 / cfg_.clock.freq_mhz;
  sc_core::sc_time mem = sc_core::SC_ZERO_TIME;
  for (auto& r : re) mem = std::max(mem, r->bus.take_local_time());
  for (auto& p : pe) mem = std::max(mem, p->bus.take_local_time());
  mem = std::max(mem, stage->bus.take_local_time());
  rec.cycles.memory = uint64_t(mem.to_seconds() * 1e9 / cyc_ns + 0.5);
  // Off-accelerator traffic (Gaussian Sharing Cache fills and write-backs) costs DRAM energy.
  const uint64_t ext = gsc.stats().fill_bytes + gsc.stats().writeback_bytes;
  dram_j_ += double(ext - ext_bytes_seen_) * 8.0 * cfg_.energy.dram_pj_per_bit * 1e-12;
  energy_j_ += double(ext - ext_bytes_seen_) * 8.0 * cfg_.energy.dram_pj_per_bit * 1e-12;
  ext_bytes_seen_ = ext;
  rec.cycles.total = std::max(rec.cycles.total, rec.cycles.memory);
  const sc_core::sc_time total(double(rec.cycles.total) * cyc_ns, sc_core::SC_NS);
  sc_core::sc_time spent = sc_core::SC_ZERO_TIME;
  if (trace_schedule_ && last_timing_) spent = replay_schedule(bus, cyc_ns);
  bus.advance(spent < total ? total - spent : sc_core::SC_ZERO_TIME);
}

sc_core::sc_time Accelerator::replay_schedule(platform::BusMaster& bus, double cyc_ns) {
  // Waveform detail on demand: step through the iteration's schedule so every RE shows its
  // subtiles (busy, subtile id) and the GMUs/Stage Buffer their activity at the modelled times.
  struct Ev {
    timing::Cycles at;
    int re;
    uint32_t subtile;
    bool start;
  };
  const auto& t = *last_timing_;
  std::vector<Ev> ev;
  ev.reserve(t.schedule.size() * 2);
  for (size_t i = 0; i < t.schedule.size(); ++i) {
    const auto& sc = t.schedule[i];
    if (sc.re < 0) continue;
    ev.push_back({sc.start, sc.re, uint32_t(i), true});
    ev.push_back({sc.retire, sc.re, uint32_t(i), false});
  }
  std::stable_sort(ev.begin(), ev.end(), [](const Ev& a, const Ev& b) { return a.at < b.at; });
  bus.sync();
  const sc_core::sc_time t0 = sc_core::sc_time_stamp();
  // (the controller's local offset is zero after sync, so kernel time is the iteration's time)
  for (const auto& e : ev) {
    const sc_core::sc_time when = t0 + sc_core::sc_time(double(e.at) * cyc_ns, sc_core::SC_NS);
    if (when > sc_core::sc_time_stamp()) sc_core::wait(when - sc_core::sc_time_stamp());
    auto& r = *re[size_t(e.re)];
    r.sig_busy.write(e.start ? 1u : 0u);
    if (e.start) r.sig_subtile.write(e.subtile);
  }
  if (!gmu.empty()) gmu[0]->sig_merges.write(uint32_t(gmu[0]->stats.merged_out));
  return sc_core::sc_time_stamp() - t0;
}

bool Accelerator::update(const FrameDescriptor& d, unsigned iteration, platform::BusMaster& bus) {
  (void)iteration;
  if (d.render_only) return true;
  if (!d.keyframe) {
    // Merging Tree (sum of per-Gaussian pose gradients) -> Pose Computing Unit.
    HostTimer host_pose("pose.functional");
    const auto tau = golden::pose_exposure_step(track_, grads_.pose, loss_.d_a, loss_.d_b, cfg_.slam.convergence);
    firmware::set_pose_matrix(pose_block_, track_.T_cw);
    pose_block_.exp_a = track_.exp_a;
    pose_block_.exp_b = track_.exp_b;
    pose_block_.iterations = uint32_t(track_.iterations);
    pose_block_.converged = track_.converged ? 1u : 0u;
    for (int i = 0; i < 6; ++i) pose_block_.tau[i] = tau[i];
    pose_block_.loss = float(loss_.loss);
    host_pose.stop();
    pose->bus.write(d.pose_addr, &pose_block_, sizeof pose_block_);
    ++pose->stats.updates;
    pose->sig_updates.write(uint32_t(pose->stats.updates));
    pose->sig_converged.write(track_.converged ? 1u : 0u);
    if (track_.converged) ++pose->stats.converged_frames;
    const sc_core::sc_time mem = pose->bus.take_local_time();
    const sc_core::sc_time compute(double(history_.back().cycles.pose) * 1e3 / cfg_.clock.freq_mhz, sc_core::SC_NS);
    pose->stats.busy_cycles += history_.back().cycles.pose;
    bus.advance(std::max(mem, compute));
    return track_.converged;
  }
  // Mapping: the PEs accumulate this view's raw-parameter gradients (PE output buffer); the
  // last view of a mapping iteration adds the isotropic regulariser and takes the Adam step.
  HostTimer host_pe("pe.functional");
  if (map_grad_acc_.size() != map_.size() || map_grad_acc_.sh_degree != map_.sh_degree ||
      map_grad_acc_.isotropic != map_.isotropic)
    map_grad_acc_ = map_.zeros_like();
  for (auto g : golden::kAllGroups) {
    auto& acc = map_grad_acc_.group(g);
    const auto& add = grads_.grads.group(g);
    for (size_t i = 0; i < acc.size(); ++i) acc[i] += add[i];
  }
  map_loss_acc_ += double(loss_.loss);
  host_pe.stop();
  {
    // The view's exposure gradients and (FRAME_FLAGS bit 4) its pose gradient, summed by the
    // Merging Tree, go back in the pose block: the host steps the keyframe poses/exposures.
    for (int i = 0; i < 6; ++i) pose_block_.grad_tau[i] = d.pose_grad ? grads_.pose[i] : 0.f;
    pose_block_.grad_a = loss_.d_a;
    pose_block_.grad_b = loss_.d_b;
    pose_block_.loss = float(loss_.loss);
    pose->bus.write(d.pose_addr, &pose_block_, sizeof pose_block_);
    pose->stats.busy_cycles += history_.back().cycles.pose;  // the tree (inside the iteration's cycles)
    bus.advance(pose->bus.take_local_time());
  }
  if (d.accumulate) return true;  // one pass per view
  HostTimer host_adam("pe.functional");
  if (!d.init_loss) map_loss_acc_ += double(golden::isotropic_loss(map_, map_grad_acc_));
  if (!external_adam_ && (!gaussian_adam_ || adam_gaussians_ != map_.size())) {
    adam_gaussians_ = map_.size();
    golden::AdamConfig ac;
    ac.lr_xyz_init = cfg_.gs.lr_xyz_init;
    ac.lr_xyz_final = cfg_.gs.lr_xyz_final;
    ac.lr_xyz_steps = cfg_.gs.lr_xyz_steps;
    ac.lr_f_dc = cfg_.gs.lr_f_dc;
    ac.lr_f_rest = cfg_.gs.lr_f_rest;
    ac.lr_opacity = cfg_.gs.lr_opacity;
    ac.lr_scaling = cfg_.gs.lr_scaling;
    ac.lr_rotation = cfg_.gs.lr_rotation;
    gaussian_adam_ = std::make_unique<golden::GaussianAdam<float>>(map_, ac);
  }
  golden::GaussianAdam<float>& adam = external_adam_ ? *external_adam_ : *gaussian_adam_;
  adam.step(map_, map_grad_acc_);
  if (mapping_iteration_ >= 0) adam.update_position_lr(mapping_iteration_);  // for the next step
  last_map_loss_ = map_loss_acc_;
  map_loss_acc_ = 0;
  map_grad_acc_.set_zero();
  host_adam.stop();
  RTGS_HOST_SCOPE("tlm.unit_transfers");
  firmware::write_store(pe[0]->bus, block_.store_addr, map_, rs_.threads);
  bus.advance(pe[0]->bus.take_local_time());  // the write-back of the updated Gaussians
  return d.max_iterations <= 1;
}

}  // namespace rtgs::modules

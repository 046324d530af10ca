#include "rtgs/modules/accelerator.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <stdexcept>

#include <fmt/format.h>

#include "rtgs/common/host_profile.hpp"
#include "rtgs/common/log.hpp"
#include "rtgs/firmware/device_blocks.hpp"
#include "rtgs/golden/se3.hpp"
#include "rtgs/platform/sim_stats.hpp"

namespace rtgs::modules {

static_assert(sizeof(firmware::PoseBlock) == kPoseBlockBytes, "the controller checks the pose block's size");

Accelerator::Accelerator(sc_core::sc_module_name name, const Config& cfg)
    : sc_module(name),
      gsc("gsc", cfg),
      tables(timing::WsuParams::from_config(cfg), uint64_t(cfg.wsu.buffer_kb) * 1024, cfg.tile.subtile * cfg.tile.subtile),
      cfg_(cfg),
      area_(timing::plugin_area(cfg)),
      eparams_(timing::EnergyParams::from_config(cfg)) {
  if (cfg.wsu.count != 0 && cfg.wsu.count != cfg.re.count)  // (config_validate says so first)
    throw std::invalid_argument(fmt::format("wsu.count ({}) must equal re.count ({}): one WSU per Rendering Engine",
                                            cfg.wsu.count, cfg.re.count));
  clock.cycle = sc_core::sc_time(1e3 / cfg.clock.freq_mhz, sc_core::SC_NS);
  const auto mp = timing::MergeParams::from_config(cfg);
  // Units, and the FIFOs between them (depths: configuration keys).
  for (int i = 0; i < cfg.re.count; ++i) {
    wsu.push_back(std::make_unique<WorkloadSchedulingUnit>(fmt::format("wsu{}", i).c_str(), i, stream, tables,
                                                           size_t(cfg.wsu.job_queue_depth)));
    re.push_back(std::make_unique<RenderingEngine>(fmt::format("re{}", i).c_str(), i, board, clock,
                                                   RenderingEngine::Buffers::from_config(cfg)));
    re.back()->jobs = &wsu.back()->jobs;
    re.back()->done = &wsu.back()->done;
  }
  std::vector<std::vector<int>> served(size_t(cfg.gmu.count));
  for (int i = 0; i < cfg.re.count; ++i) served[size_t(mp.gmu_of(i))].push_back(i);
  for (int g = 0; g < cfg.gmu.count; ++g) {
    gmu.push_back(std::make_unique<GradientMergingUnit>(fmt::format("gmu{}", g).c_str(), g, int(served[size_t(g)].size()),
                                                        size_t(cfg.re.grad_queue_depth),
                                                        size_t(cfg.gmu.stage_queue_depth), board, clock));
    for (size_t k = 0; k < served[size_t(g)].size(); ++k) re[size_t(served[size_t(g)][k])]->grads = gmu.back()->inputs[k].get();
  }
  StageBuffer::Params sp;
  sp.model = StageParams::from_config(cfg);
  sp.accumulate_cycles = cfg.stage.accumulate_cycles;
  sp.ports = cfg.stage.ports;
  sp.pes = cfg.pe.count;
  sp.pe_depth = size_t(cfg.stage.pe_queue_depth);
  stage = std::make_unique<StageBuffer>("stage", sp, board, clock);
  for (auto& g : gmu)
    if (!g->inputs.empty()) stage->bind_input(g->stage_queue);
  tree = std::make_unique<MergingTree>("tree", cfg.pe.count, size_t(cfg.pe.count) * size_t(cfg.pose.tree_queue_depth),
                                       board, clock);
  for (int i = 0; i < cfg.pe.count; ++i) {
    const uint64_t npe = uint64_t(std::max(1, cfg.pe.count));
    pe.push_back(std::make_unique<PreprocessingEngine>(
        fmt::format("pe{}", i).c_str(), i, board, clock,
        PreprocessingEngine::Buffers{uint64_t(cfg.pe.buffer3d_kb) * 1024 / npe, uint64_t(cfg.pe.output_buffer_kb) * 1024 / npe}));
    pe.back()->in = stage->to_pe[size_t(i)].get();
    pe.back()->tree = &tree->in;
  }
  pose = std::make_unique<PoseUnit>("pose", board, clock);
  tree->out = &pose->totals;
  // Every unit reaches memory through the Gaussian Sharing Cache, on its own socket.
  for (auto& r : re) r->bus.socket.bind(gsc.socket);
  stage->bus.socket.bind(gsc.socket);
  for (auto& p : pe) p->bus.socket.bind(gsc.socket);
  pose->bus.socket.bind(gsc.socket);
  rs_.tile = cfg.tile.size;
  rs_.subtile = cfg.tile.subtile;
  rs_.threads = cfg.sim.threads;
  rs_.count_subtile_lists = cfg.re.fragment_rule != "tile_list";  // the units' workload (fragment rule)
  if (cfg.sim.lookahead) lookahead_ = std::make_unique<golden::Lookahead>();
}

Accelerator::~Accelerator() = default;

const timing::TimingParams& Accelerator::params_for(uint32_t tech) {
  if (!params_ || params_tech_ != tech) {
    Config cfg = cfg_;
    // The technique switches in force are the TECH register's (the driver may override config).
    cfg.tech.re_pe_pipelining = tech & 1u;
    cfg.tech.rb_reuse = tech & 2u;
    cfg.tech.wsu_pairing = tech & 4u;
    cfg.tech.subtile_streaming = tech & 8u;
    cfg.tech.gmu = tech & 16u;
    params_ = std::make_unique<timing::TimingParams>(timing::TimingParams::from_config(cfg));
    params_tech_ = tech;
  }
  return *params_;
}

uint64_t Accelerator::l2_bytes() const { return memory_probe_ ? memory_probe_().l2_bytes : 0; }
uint64_t Accelerator::dram_bytes() const { return memory_probe_ ? memory_probe_().dram_bytes : 0; }

std::array<timing::UnitActions, timing::kUnitKinds> Accelerator::unit_actions() const {
  std::array<timing::UnitActions, timing::kUnitKinds> a{};
  for (const auto& u : re) a[timing::kRe] += u->actions;
  for (const auto& u : wsu) a[timing::kWsu] += u->actions;
  for (const auto& u : gmu) a[timing::kGmu] += u->actions;
  a[timing::kStage] += stage->actions;
  for (const auto& u : pe) a[timing::kPe] += u->actions;
  a[timing::kTree] += tree->actions;
  a[timing::kPose] += pose->actions;
  return a;
}

timing::MemoryActions Accelerator::memory_actions() const {
  timing::MemoryActions m = memory_probe_ ? memory_probe_() : timing::MemoryActions{};
  const auto g = gsc.actions();
  m.gsc_line_accesses = g.line_accesses;
  m.gsc_fills = g.fills;
  m.gsc_writebacks = g.writebacks;
  return m;
}

timing::EnergyBreakdown Accelerator::charge_energy() {
  const auto acts = unit_actions();
  const auto mem = memory_actions();
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  timing::EnergyBreakdown e;
  if (simulate_units_) {
    std::array<timing::UnitActions, timing::kUnitKinds> d = acts;
    for (size_t u = 0; u < d.size(); ++u) d[u] -= actions_seen_[u];
    timing::MemoryActions dm = mem;
    dm -= mem_seen_;
    e = timing::dynamic_energy(d, area_.buffer_macro_kb, area_.gsc_kb, area_.gsc_line_bytes, dm, eparams_);
    // Leakage of every unit over the time since the last charge (not power-gated when idle).
    const double secs = (now - static_charged_).to_seconds();
    for (size_t u = 0; u < timing::kUnitKinds; ++u)
      e.static_j[u] = area_.units[u].leak_w * double(area_.units[u].instances) * secs;
    energy_total_ += e;
  }
  actions_seen_ = acts;
  mem_seen_ = mem;
  static_charged_ = now;
  return e;
}

void Accelerator::pose_command(PoseCommand::Kind k, uint64_t addr, void* data, size_t size, bool update,
                               bool converged) {
  const uint64_t before = pose->commands_done();
  pose->commands.write(PoseCommand{k, addr, data, size, update, converged});
  while (pose->commands_done() == before) platform::sim_wait(pose->done_event());
  if (auto e = pose->error()) std::rethrow_exception(e);
}

void Accelerator::begin_frame(const FrameDescriptor& d) {
  // The Pose Unit loads the pose block through its socket; the observation is read
  // functionally (the REs' loss units fetch their pixels per subtile).
  pose_command(PoseCommand::Load, d.pose_addr, &pose_block_, sizeof pose_block_);
  if (pose_block_.magic != firmware::kPoseMagic)
    throw std::runtime_error(fmt::format("no pose block at 0x{:x} (bad magic)", d.pose_addr));
  track_ = golden::TrackingState<float>::start(firmware::pose_matrix(pose_block_), cfg_.slam.lr_trans,
                                              cfg_.slam.lr_rot, cfg_.slam.lr_exposure);
  track_.exp_a = pose_block_.exp_a;
  track_.exp_b = pose_block_.exp_b;
  {
    RTGS_HOST_SCOPE("tlm.unit_transfers");
    firmware::read_observation_into(pose->bus, d.image_addr, d.image_size, obs_, /*functional=*/true);
  }
  obs_addr_ = d.image_addr;
  // The WSU tables are kept across frames and views while the image layout stays (a subtile id
  // names the same pixels); another resolution makes them meaningless.
  if (obs_.color.w != tables_w_ || obs_.color.h != tables_h_) {
    tables.reset();
    tables_w_ = obs_.color.w;
    tables_h_ = obs_.color.h;
  }
  frame_seq_ = d.seq;
  frame_open_ = true;
}

void Accelerator::compute_gradients(const FrameDescriptor& d, unsigned iteration, platform::BusMaster& bus) {
  if (functional_job_.pending()) {  // left by an iteration that failed: wait and drop
    try {
      functional_job_.wait();
    } catch (...) {
    }
  }
  if (iteration == 0) frame_energy_j_ = 0;
  if (d.render_only) return render_frame(d, bus);
  if (!frame_open_ || d.seq != frame_seq_ || iteration == 0) begin_frame(d);
  // Inputs, functionally (the units' own transactions carry their timing): the SMs' projected
  // + sorted Gaussians and the 3D store.
  {
    RTGS_HOST_SCOPE("tlm.unit_transfers");
    firmware::read_projected_into(pose->bus, d.gauss_addr, block_, rs_.threads, /*functional=*/true);
    firmware::load_store_into(pose->bus, block_.store_addr, map_, rs_.threads, /*functional=*/true);
  }
  const auto& cam = block_.cam;
  if (cam.width != obs_.color.w || cam.height != obs_.color.h)
    throw std::runtime_error(fmt::format("projected block is {}x{} but the observation is {}x{}", cam.width,
                                         cam.height, obs_.color.w, obs_.color.h));
  if (block_.proj.radius.size() != map_.size())
    throw std::runtime_error("projected block and Gaussian store disagree on the Gaussian count");

  // Step 3 forward pass (golden library, hardware order): the units' workload depends on it alone.
  {
    RTGS_HOST_SCOPE("re.functional");
    if (!lookahead_ || !lookahead_->take_forward(block_.proj, block_.bins, block_.sub, cam, rs_, fwd_))
      golden::forward_into(block_.proj, block_.bins, cam, rs_, fwd_);  // reuses the buffers
  }
  build_work(d);
  if (snapshot_pending_ && !d.keyframe && simulate_units_) {
    auto& s = *snapshot_pending_;
    s.width = fwd_.width;
    s.height = fwd_.height;
    s.visited = fwd_.visited;
    s.schedule.clear();
    s.re_count = int(re.size());
    board.snapshot = snapshot_pending_;
    snapshot_pending_ = nullptr;
  }
  // The rest of the arithmetic on the host threads while the units run: loss, Step 4 backward,
  // Step 5 (the SystemC thread joins it once the units are done).
  const bool scores = work_.scores;
  // The Adam step's state (the PEs' moment traffic carries its timing): read now, so that the
  // step can run with the backward pass.
  golden::GaussianAdam<float>* adam = d.keyframe && !d.accumulate ? &load_optimizer(d) : nullptr;
  functional_job_.run([this, d, scores, adam] {
    HostTimer host_re("re.functional");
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
    golden::backward_into(block_.proj, block_.bins, fwd_, block_.cam, loss_.d_color, loss_.d_depth, rs_, g2_);
    host_re.stop();
    // Step 5 on the Preprocessing Engines' data: for the Gaussians the SMs rendered, the
    // projection intermediates are recomputed from the 3D store inside the pass.
    HostTimer host_pe("pe.functional");
    golden::RasterSettings rs = rs_;
    rs.dilation = block_.dilation;  // the SMs' projection settings (scaled when downsampled)
    grads_ = golden::preprocess_backward_recompute(map_, block_.cam, block_.proj.radius, g2_, rs,
                                                   /*want_param_grads=*/d.keyframe,
                                                   /*want_pose=*/!d.keyframe || d.pose_grad,
                                                   /*want_per_gaussian=*/scores);
    // Pruning scores for the SMs: |dL/dmu| + lambda |dL/dSigma| (RTGS adaptive pruning).
    if (scores) {
      scores_.resize(map_.size());
      for (size_t i = 0; i < scores_.size(); ++i)
        scores_[i] = grads_.mean3d_grad_norm[i] + float(cfg_.algo.prune_lambda) * grads_.cov3d_grad_norm[i];
    }
    host_pe.stop();
    if (pending_.sampled) cross_check(d);
    if (d.keyframe) {
      mapping_step(d, adam);
      // The next view's Steps 1-3 on another host thread while the units run: the map as the
      // next view will see it (after the Adam step on a mapping iteration's last view), the
      // camera predicted by the lookahead (views come round in the same order).
      if ((adam != nullptr || d.accumulate) && d.max_iterations <= 1 && lookahead_) lookahead_->start(map_, rs_);
    }
  });
  IterationRecord rec;
  rec.cycles = run_units(bus);
  if (board.snapshot) {
    board.snapshot->duration_ns = double(rec.cycles.total) * clock.cycle.to_seconds() * 1e9;
    board.snapshot->taken = true;
    board.snapshot = nullptr;
  }
  {
    RTGS_HOST_SCOPE("functional.wait");
    functional_job_.wait();  // rethrows what the arithmetic threw
  }
  if (scores && !scores_.empty()) {
    // The scores' bytes (the PEs' transactions carried their timing).
    RTGS_HOST_SCOPE("tlm.unit_transfers");
    pe[0]->bus.write_functional(d.grad_addr, scores_.size() * 4,
                                [&](uint8_t* p) { std::memcpy(p, scores_.data(), scores_.size() * 4); });
  }
  rec.iteration = iteration;
  rec.keyframe = d.keyframe;
  rec.loss = double(loss_.loss);
  rec.pose_grad = grads_.pose;
  rec.d_a = loss_.d_a;
  rec.d_b = loss_.d_b;
  finish_iteration(d, rec);
}

UnitCycles Accelerator::run_units(platform::BusMaster& bus) {
  RTGS_HOST_SCOPE("units");
  bus.sync();  // the units start at the controller's time
  if (!simulate_units_) {  // fast-forward: the iteration's arithmetic only
    ++fast_forwarded_;
    last_energy_ = charge_energy();  // (nothing is charged while fast-forwarding)
    return UnitCycles{};
  }
  // The iteration's record carries the energy since the previous one: the leakage and the
  // pose-block traffic in between, then the iteration's own.
  const timing::EnergyBreakdown gap = charge_energy();
  const sc_core::sc_time t0 = sc_core::sc_time_stamp();
  work_.generation = ++generation_;
  board.work = &work_;
  board.start = t0;
  std::vector<uint64_t> gmu_busy0, stall0;
  for (auto& g : gmu) gmu_busy0.push_back(g->activity.totals()[Activity::kBusy]);
  for (auto& r : re) stall0.push_back(r->stats.memory_stall_cycles);
  set_window(true);
  const uint64_t before = pose->iterations_done();
  stream.start(&work_, work_.params->streaming, int(re.size()));
  while (pose->iterations_done() == before) platform::sim_wait(pose->done_event());
  set_window(false);
  const sc_core::sc_time t1 = sc_core::sc_time_stamp();
  UnitCycles c;
  c.total = uint64_t(clock.to_cycles(t1 - t0));
  sc_core::sc_time re_end = t0, pe_end = t0;
  for (auto& r : re) re_end = std::max(re_end, r->last_done);
  for (auto& p : pe) pe_end = std::max(pe_end, p->last_done);
  c.re = uint64_t(clock.to_cycles(re_end - t0));
  c.pe = uint64_t(clock.to_cycles(pe_end - t0));
  c.pose = c.total > std::max(c.re, c.pe) ? c.total - std::max(c.re, c.pe) : 0;
  for (size_t g = 0; g < gmu.size(); ++g)
    c.gmu = std::max(c.gmu, uint64_t(clock.to_cycles(sc_core::sc_time::from_value(
                                gmu[g]->activity.totals()[Activity::kBusy] - gmu_busy0[g]))));
  for (size_t r = 0; r < re.size(); ++r) c.memory = std::max(c.memory, re[r]->stats.memory_stall_cycles - stall0[r]);
  // Energy of the iteration: the units' actions, the accelerator's memory actions, leakage.
  last_energy_ = gap;
  last_energy_ += charge_energy();
  frame_energy_j_ += last_energy_.total_j();
  return c;
}

void Accelerator::set_window(bool open) {
  for (auto& u : wsu) u->activity.window(open);
  for (auto& u : re) u->activity.window(open);
  for (auto& u : gmu) u->activity.window(open);
  stage->activity.window(open);
  for (auto& u : pe) u->activity.window(open);
  tree->activity.window(open);
  pose->activity.window(open);
}

std::map<std::string, uint64_t> Accelerator::counters() const {
  // The values in a fixed order (the keys' order below); called twice per iteration, so the
  // keys are built once.
  const timing::EnergyBreakdown& e = energy_total_;
  auto pj = [](double j) { return uint64_t(j * 1e12 + 0.5); };
  std::vector<uint64_t> v;
  v.reserve(counter_keys_.size());
  for (size_t u = 0; u < timing::kUnitKinds; ++u) {
    v.push_back(pj(e.datapath_j[u]));
    v.push_back(pj(e.static_j[u]));
  }
  for (size_t b = 0; b < timing::kBuffers; ++b) v.push_back(pj(e.buffer_j[b]));
  v.push_back(pj(e.gsc_j));
  v.push_back(pj(e.l2_j));
  v.push_back(pj(e.dram_j));
  for (const Activity::Totals& t : activity_totals())
    for (int s = 0; s < Activity::kStates; ++s) v.push_back(t[size_t(s)]);
  if (counter_keys_.size() != v.size()) {
    auto& k = counter_keys_;
    k.clear();
    for (size_t u = 0; u < timing::kUnitKinds; ++u) {
      k.push_back(std::string("energy_pj.datapath.") + timing::kUnitNames[u]);
      k.push_back(std::string("energy_pj.static.") + timing::kUnitNames[u]);
    }
    for (size_t b = 0; b < timing::kBuffers; ++b) k.push_back(std::string("energy_pj.sram.") + timing::kBufferNames[b]);
    k.insert(k.end(), {"energy_pj.gsc", "energy_pj.l2", "energy_pj.dram"});
    for (const auto& a : activity())
      for (int s = 0; s < Activity::kStates; ++s) k.push_back("act." + a.first + "." + Activity::kNames[s]);
    if (k.size() != v.size()) throw std::logic_error("Accelerator::counters: keys and values disagree");
    counter_order_.resize(k.size());
    std::iota(counter_order_.begin(), counter_order_.end(), 0u);
    std::sort(counter_order_.begin(), counter_order_.end(), [&](uint32_t x, uint32_t y) { return k[x] < k[y]; });
    for (size_t i = 1; i < k.size(); ++i)
      if (k[counter_order_[i - 1]] == k[counter_order_[i]])
        throw std::logic_error("Accelerator::counters: duplicate key " + k[counter_order_[i]]);
  }
  std::map<std::string, uint64_t> c;
  for (uint32_t i : counter_order_) c.emplace_hint(c.end(), counter_keys_[i], v[i]);
  return c;
}

std::vector<std::pair<std::string, Activity::Totals>> Accelerator::activity() const {
  std::vector<std::string> names;
  for (const auto& u : wsu) names.push_back(fmt::format("wsu{}", u->index()));
  for (const auto& u : re) names.push_back(fmt::format("re{}", u->index()));
  for (const auto& u : gmu) names.push_back(fmt::format("gmu{}", u->index()));
  names.push_back("stage");
  for (const auto& u : pe) names.push_back(fmt::format("pe{}", u->index()));
  names.push_back("tree");
  names.push_back("pose");
  names.push_back("gsc");
  const std::vector<Activity::Totals> t = activity_totals();
  std::vector<std::pair<std::string, Activity::Totals>> a;
  for (size_t i = 0; i < t.size(); ++i) a.emplace_back(names.at(i), t[i]);
  return a;
}

std::vector<Activity::Totals> Accelerator::activity_totals() const {
  std::vector<Activity::Totals> a;
  a.reserve(wsu.size() + re.size() + gmu.size() + pe.size() + 4);
  for (const auto& u : wsu) a.push_back(u->activity.totals());
  for (const auto& u : re) a.push_back(u->activity.totals());
  for (const auto& u : gmu) a.push_back(u->activity.totals());
  a.push_back(stage->activity.totals());
  for (const auto& u : pe) a.push_back(u->activity.totals());
  a.push_back(tree->activity.totals());
  a.push_back(pose->activity.totals());
  // The cache: its ports' mean occupancy is its busy time; it has no other state.
  Activity::Totals g{};
  const uint64_t now = sc_core::sc_time_stamp().value();
  const uint64_t ports = std::max<uint64_t>(1, gsc.ports());
  g[Activity::kBusy] = std::min<uint64_t>(now, gsc.stats().port_busy.value() / ports);
  g[Activity::kIdle] = now - g[Activity::kBusy];
  a.push_back(g);
  return a;
}

void Accelerator::finish_iteration(const FrameDescriptor& d, IterationRecord& rec) {
  rec.frame = d.frame_id;
  for (uint32_t v : fwd_.visited) rec.fragments_visited += v;
  for (uint32_t v : fwd_.blended) rec.fragments_blended += v;
  rec.pixels = fwd_.final_T.size();
  rec.early_terminated = early_terminated_;
  rec.intersections = block_.bins.num_intersections();
  if (simulate_units_) ++checks_.iterations;  // (the cross-checks' cadence: simulated iterations)
  if (pending_.sampled) {
    auto& c = checks_;
    ++c.sampled;
    c.unit_re_cycles += rec.cycles.re;
    c.analytic_cycles += pending_.analytic;
    c.gmu_latency += pending_.gmu_latency;
    c.atomic_latency += pending_.atomic_latency;
    c.fwd_unpaired += pending_.fwd_unpaired;
    c.fwd_paired += pending_.fwd_paired;
    pending_.sampled = false;
  }
  fragments_total_ += rec.fragments_visited;
  totals_.re += rec.cycles.re;
  totals_.gmu += rec.cycles.gmu;
  totals_.pe += rec.cycles.pe;
  totals_.pose += rec.cycles.pose;
  totals_.memory += rec.cycles.memory;
  totals_.fragments += rec.fragments_visited;
  history_.push_back(rec);
  if (d.stats_addr != 0) {
    // The iteration's record in the statistics block, through the Pose Unit's socket.
    const uint64_t off = firmware::kStatsRecordsOffset + uint64_t(rec.iteration) * sizeof(firmware::IterationStats);
    if (off + sizeof(firmware::IterationStats) > d.stats_size)
      throw std::runtime_error(fmt::format("statistics block of {} bytes cannot hold the record of iteration {}",
                                           d.stats_size, rec.iteration));
    firmware::IterationStats st;
    st.iteration = rec.iteration;
    st.flags = (d.keyframe ? 1u : 0u) | (d.render_only ? 2u : 0u);
    st.cycles = rec.cycles.total;
    st.re_cycles = rec.cycles.re;
    st.gmu_cycles = rec.cycles.gmu;
    st.pe_cycles = rec.cycles.pe;
    st.pose_cycles = rec.cycles.pose;
    st.memory_stall_cycles = rec.cycles.memory;
    st.intersections = rec.intersections;
    st.fragments_visited = rec.fragments_visited;
    st.fragments_blended = rec.fragments_blended;
    st.pixels = rec.pixels;
    st.early_terminated = rec.early_terminated;
    st.loss = rec.loss;
    st.energy_j = last_energy_.total_j();
    pose_command(PoseCommand::Store, d.stats_addr + off, &st, sizeof st);
  }
}

void Accelerator::end_frame(const FrameDescriptor& d, unsigned iterations, platform::BusMaster& bus) {
  (void)bus;
  frame_energy_j_ += charge_energy().total_j();
  if (d.stats_addr == 0) return;
  struct ChargeAtEnd {  // the statistics stores below are the frame's too (in the run's energy)
    Accelerator* a;
    ~ChargeAtEnd() { a->charge_energy(); }
  } charge_at_end{this};
  // Header and frame outputs (what the host's SLAM reads back: visibility, last render,
  // densification statistics), through the Pose Unit's socket.
  const uint32_t outputs = d.render_only ? 0u : d.keyframe ? firmware::kMappingOutputs : firmware::kTrackingOutputs;
  const size_t n = block_.proj.radius.size();
  const int w = fwd_.width, h = fwd_.height;
  const auto lay = firmware::stats_layout(iterations, outputs, n, w, h);
  if (lay.bytes > d.stats_size)
    throw std::runtime_error(fmt::format("statistics block of {} bytes cannot hold {} records and the outputs of {} "
                                         "Gaussians at {}x{} ({} bytes needed)",
                                         d.stats_size, iterations, n, w, h, lay.bytes));
  firmware::StatsHeader hd;
  hd.frame_id = d.frame_id;
  hd.seq = d.seq;
  hd.records = iterations;
  hd.gaussians = uint32_t(n);
  hd.width = uint32_t(w);
  hd.height = uint32_t(h);
  hd.outputs = outputs;
  hd.outputs_offset = outputs ? lay.outputs : 0;
  hd.frame_loss = d.keyframe && !d.render_only && !d.accumulate ? last_map_loss_ : double(loss_.loss);
  hd.energy_j = frame_energy_j_;
  if (outputs) {
    std::vector<uint8_t> img(lay.bytes - lay.outputs, 0);
    auto put = [&](int bit, const void* src, size_t bytes) {
      if (outputs & (1u << bit)) std::memcpy(img.data() + (lay.offset[size_t(bit)] - lay.outputs), src, bytes);
    };
    put(0, fwd_.n_touched.data(), n * 4);
    put(1, block_.proj.radius.data(), n * 4);
    if (outputs & firmware::kOutGrad2dNorm) {
      std::vector<float> g(n);
      for (size_t i = 0; i < n; ++i) g[i] = float(g2_.mean2d_ndc(i, w, h).norm());
      put(2, g.data(), n * 4);
    }
    put(3, fwd_.depth.data.data(), size_t(w) * size_t(h) * 4);
    put(4, fwd_.opacity.data.data(), size_t(w) * size_t(h) * 4);
    pose_command(PoseCommand::Store, d.stats_addr + lay.outputs, img.data(), img.size());
  }
  pose_command(PoseCommand::Store, d.stats_addr, &hd, sizeof hd);
}

golden::GaussianAdam<float>& Accelerator::load_optimizer(const FrameDescriptor& d) {
  const bool fresh = !gaussian_adam_;
  if (fresh) {
    golden::AdamConfig ac;
    ac.lr_xyz_init = cfg_.gs.lr_xyz_init;
    ac.lr_xyz_final = cfg_.gs.lr_xyz_final;
    ac.lr_xyz_steps = cfg_.gs.lr_xyz_steps;
    ac.lr_f_dc = cfg_.gs.lr_f_dc;
    ac.lr_f_rest = cfg_.gs.lr_f_rest;
    ac.lr_opacity = cfg_.gs.lr_opacity;
    ac.lr_scaling = cfg_.gs.lr_scaling;
    ac.lr_rotation = cfg_.gs.lr_rotation;
    gaussian_adam_ = std::make_unique<golden::GaussianAdam<float>>(ac);
  }
  auto& adam = *gaussian_adam_;
  if (d.opt_addr != 0) {
    // The state software keeps in shared memory (the PEs' per-batch moment traffic carries
    // the timing; the bytes move here).
    const uint64_t need = firmware::optimizer_bytes(map_.size(), map_.sh_degree, map_.isotropic);
    if (need > d.opt_size)
      throw std::runtime_error(fmt::format("optimiser block of {} bytes cannot hold the state of {} Gaussians ({} bytes)",
                                           d.opt_size, map_.size(), need));
    RTGS_HOST_SCOPE("tlm.unit_transfers");
    pe[0]->bus.read_functional(d.opt_addr, need, [&](const uint8_t* p) {
      firmware::parse_optimizer_into(p, need, map_, adam, rs_.threads);
    });
  } else if (fresh || adam_gaussians_ != map_.size()) {
    adam.reset(map_);
  }
  adam_gaussians_ = map_.size();
  return adam;
}

void Accelerator::render_frame(const FrameDescriptor& d, platform::BusMaster& bus) {
  {
    RTGS_HOST_SCOPE("tlm.unit_transfers");
    firmware::read_projected_into(pose->bus, d.gauss_addr, block_, rs_.threads, /*functional=*/true);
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
  build_work(d);
  IterationRecord rec;
  rec.cycles = run_units(bus);
  re[0]->bus.write_functional(d.grad_addr, px * 16, [&](uint8_t* p) {
    std::memcpy(p, fwd_.color.data.data(), px * 12);
    std::memcpy(p + px * 12, fwd_.depth.data.data(), px * 4);
  });
  finish_iteration(d, rec);
}

bool Accelerator::update(const FrameDescriptor& d, unsigned iteration, platform::BusMaster& bus) {
  (void)iteration;
  (void)bus;
  if (d.render_only) return true;
  if (!d.keyframe) {
    // The Pose Unit's update (Merging Tree sum -> Adam on tau, exposure; golden arithmetic),
    // written back through its socket now that the SMs' pruning is done.
    {
      HostTimer host_pose("pose.functional");
      const auto tau = golden::pose_exposure_step(track_, grads_.pose, loss_.d_a, loss_.d_b, cfg_.slam.convergence);
      firmware::set_pose_matrix(pose_block_, track_.T_cw);
      pose_block_.exp_a = track_.exp_a;
      pose_block_.exp_b = track_.exp_b;
      pose_block_.iterations = uint32_t(track_.iterations);
      pose_block_.converged = track_.converged ? 1u : 0u;
      for (int i = 0; i < 6; ++i) pose_block_.tau[i] = tau[i];
      pose_block_.loss = float(loss_.loss);
    }
    pose_command(PoseCommand::Store, d.pose_addr, &pose_block_, sizeof pose_block_, /*update=*/true, track_.converged);
    return track_.converged;
  }
  // Mapping (the arithmetic ran with the backward pass, mapping_step): the view's exposure
  // gradients and (FRAME_FLAGS bit 4) its pose gradient, summed by the Merging Tree, go back in
  // the pose block: the host steps the keyframe poses/exposures.
  for (int i = 0; i < 6; ++i) pose_block_.grad_tau[i] = d.pose_grad ? grads_.pose[i] : 0.f;
  pose_block_.grad_a = loss_.d_a;
  pose_block_.grad_b = loss_.d_b;
  pose_block_.loss = float(loss_.loss);
  pose_command(PoseCommand::Store, d.pose_addr, &pose_block_, sizeof pose_block_);
  if (d.accumulate) return true;  // one pass per view
  golden::GaussianAdam<float>& adam = *gaussian_adam_;
  // The updated Gaussians' bytes (the PEs' per-batch write-backs carried their timing).
  RTGS_HOST_SCOPE("tlm.unit_transfers");
  firmware::write_store_functional(pe[0]->bus, block_.store_addr, map_, rs_.threads);
  if (d.opt_addr != 0)
    pe[0]->bus.write_functional(d.opt_addr, firmware::optimizer_bytes(map_.size(), map_.sh_degree, map_.isotropic),
                                [&](uint8_t* p) { firmware::serialize_optimizer_into(adam, map_, p, rs_.threads); });
  return d.max_iterations <= 1;
}

void Accelerator::mapping_step(const FrameDescriptor& d, golden::GaussianAdam<float>* adam) {
  // The PEs accumulate this view's raw-parameter gradients (PE output buffer); the last view of
  // a mapping iteration adds the isotropic regulariser and takes the Adam step.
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
  if (d.accumulate || adam == nullptr) return;
  if (!d.init_loss) map_loss_acc_ += double(golden::isotropic_loss(map_, map_grad_acc_));
  adam->step(map_, map_grad_acc_);
  last_map_loss_ = map_loss_acc_;
  map_loss_acc_ = 0;
  map_grad_acc_.set_zero();
}

}  // namespace rtgs::modules

#include "rtgs/soc/platform_backend.hpp"

#include <fmt/format.h>

#include "rtgs/common/host_profile.hpp"

#include "rtgs/driver/rtgs_driver.h"
#include "rtgs/firmware/formats.hpp"
#include "rtgs/firmware/kernels.hpp"
#include "rtgs/firmware/protocol.hpp"
#include "rtgs/golden/rasterizer.hpp"
#include "rtgs/rtgs_regs.h"
#include "rtgs/slam/functional_backend.hpp"
#include "rtgs/slam/pruning.hpp"

namespace rtgs::soc {

PlatformBackend::PlatformBackend(Soc& soc, platform::HostCpu& host)
    : soc_(soc), host_(host), prev_(std::make_shared<firmware::ProjectedBlock>()) {
  // Carve the modelled DRAM: store, projected block, observation, gradient buffer (a quarter
  // each of what is left after the protocol area), pose block in the driver scratch area.
  const uint64_t base = 0x100000, dram = soc.dram.size();
  if (dram < 64ull << 20) throw std::runtime_error("the SLAM run needs dram.size_mb >= 64");
  const uint64_t quarter = ((dram - base) / 4) & ~0xFFFFFull;
  lay_.store = base;
  lay_.block = base + quarter;
  lay_.obs = base + 2 * quarter;
  lay_.grad = base + 3 * quarter;
  lay_.pose = RTGS_DESC_BASE;
  lay_.block_bytes = lay_.obs_bytes = lay_.grad_bytes = quarter;
  const int rc = rtgs_init(host.port(), uint64_t(soc.cfg.sim.flag_timeout_us * 4e3), uint64_t(soc.cfg.sim.poll_interval_ns));
  if (rc != 0) throw std::runtime_error(fmt::format("rtgs_init: {}", rtgs_strerror(rc)));
  rtgs_set_poll_backoff(uint64_t(soc.cfg.sim.poll_max_interval_ns));
  // The host sleeps on the RTGS interrupt line while a frame runs (a watchdog re-checks STATUS).
  if (const int irc = rtgs_set_interrupts(true, 0); irc != 0)
    throw std::runtime_error(fmt::format("rtgs_set_interrupts: {}", rtgs_strerror(irc)));
}

void PlatformBackend::put_map(const golden::GaussianMap<float>& map) {
  const uint64_t bytes = firmware::store_bytes(map.size(), map.sh_degree, map.isotropic);
  if (bytes > lay_.block - lay_.store)
    throw std::runtime_error(fmt::format("the map ({} Gaussians, {} bytes) does not fit its DRAM area of {} bytes; raise dram.size_mb",
                                         map.size(), bytes, lay_.block - lay_.store));
  firmware::serialize_store_into(map, soc_.mem_ptr(lay_.store, bytes), soc_.cfg.sim.threads);  // the host's write, in place
}

void PlatformBackend::put_obs(const golden::Observation<float>& obs) {
  const uint64_t bytes = firmware::observation_bytes(obs);
  if (bytes > lay_.obs_bytes) throw std::runtime_error("observation does not fit its DRAM area");
  firmware::serialize_observation_into(obs, soc_.mem_ptr(lay_.obs, bytes));
}

firmware::FrameKernels PlatformBackend::preprocess_kernels(const golden::Camera<float>& cam,
                                                           std::shared_ptr<slam::PruningPolicy> policy,
                                                           double dilation_scale) {
  const auto& cfg = soc_.cfg;
  golden::RasterSettings rs;
  rs.dilation *= dilation_scale;  // reduced-resolution tracking keeps the blur in scene units
  rs.tile = cfg.tile.size;
  rs.subtile = cfg.tile.subtile;
  rs.threads = cfg.sim.threads;
  firmware::FrameKernels k;
  auto prev = prev_;
  const Layout lay = lay_;
  // Steps 1-2 on the SMs for the pose the Pose Unit left in the pose block. With adaptive
  // pruning the policy decides the render mask and when the tile lists are re-sorted (reused
  // in between); without it every iteration re-sorts (MonoGS).
  k.preprocess = [prev, lay, cam, rs, policy](platform::SmCluster& sm, unsigned) {
    firmware::PoseBlock pb;
    sm.bus.read(lay.pose, &pb, sizeof pb);
    auto c = cam;
    c.set_T_cw(firmware::pose_matrix(pb));
    bool resort = true;
    const uint8_t* mask = nullptr;
    if (policy) {
      resort = policy->begin_iteration();
      mask = policy->render_mask().data();
    }
    firmware::kernel_preprocess(sm, lay.store, c, rs, mask, resort, *prev, lay.block);
  };
  if (policy) {
    const double prune_ns = cfg.sm.prune_ns_per_gaussian;
    // Pruning on the SMs after gradient_ready: the PEs' scores from the gradient buffer.
    k.prune = [prev, lay, policy, prune_ns](platform::SmCluster& sm, unsigned) {
      const size_t n = policy->gaussians();
      std::vector<float> scores(n);
      if (n) sm.bus.read(lay.grad, scores.data(), n * 4);
      {
        RTGS_HOST_SCOPE("sm.firmware");
        policy->end_iteration(scores.data(), prev->proj.radius.data(), prev->bins.num_intersections());
      }
      sm.compute("prune", prune_ns * double(n));
    };
  }
  return k;
}

void PlatformBackend::run_frame(bool keyframe, uint32_t iterations, uint32_t map_flags,
                                const firmware::FrameKernels& k) {
  const auto& cfg = soc_.cfg;
  rtgs_frame_config fc{uint32_t(std::min<uint64_t>(lay_.block_bytes, 0xFFFFFFFFu)),
                       uint32_t(std::min<uint64_t>(lay_.obs_bytes, 0xFFFFFFFFu)),
                       uint32_t(std::min<uint64_t>(lay_.grad_bytes, 0xFFFFFFFFu)), iterations,
                       modules::tech_mask(cfg), 0, map_flags, k.prune ? 0u : 1u};  // no prune kernel: no scores
  rtgs_set_frame_config(&fc);
  const uint32_t frame = frame_counter_++;
  auto p = firmware::SmFrameParams::make(cfg, rtgs_next_seq(), frame, keyframe);
  std::string sm_error;
  soc_.sm.launch([p, k, &sm_error](platform::SmCluster& sm) { sm_error = firmware::sm_run_frame(sm, p, k).error; });
  int rc = RTGS_execute(int(frame), keyframe, reinterpret_cast<void*>(lay_.block), reinterpret_cast<void*>(lay_.obs),
                        reinterpret_cast<void*>(lay_.grad), reinterpret_cast<void*>(lay_.pose));
  if (rc == 0) rc = RTGS_check_status(int(frame), true);
  host_.bus.sync();
  while (!soc_.sm.idle()) sc_core::wait(soc_.sm.idle_event());
  if (rc != RTGS_IDLE || !sm_error.empty()) {
    uint64_t addr = 0;
    const uint32_t code = rtgs_last_error(&addr);
    throw std::runtime_error(fmt::format("frame {}: driver '{}' (device error code {}, address 0x{:x}){}", frame,
                                         rtgs_strerror(rc), code, addr, sm_error.empty() ? "" : "; SM: " + sm_error));
  }
}

std::map<std::string, uint64_t> PlatformBackend::snapshot() const {
  std::map<std::string, uint64_t> c;
  const auto& t = soc_.accel.totals();  // running sums: a snapshot costs O(1), not O(history)
  c["re_cycles"] = t.re;
  c["gmu_cycles"] = t.gmu;
  c["pe_cycles"] = t.pe;
  c["pose_cycles"] = t.pose;
  c["memory_cycles"] = t.memory;
  c["fragments"] = t.fragments;
  c["dram_bytes"] = soc_.dram.bytes_total();
  const auto& rs = soc_.router.stats();
  c["host_bytes"] = rs.bytes[platform::kInitHost];
  c["sm_bytes"] = rs.bytes[platform::kInitSm];
  c["rtgs_bytes"] = rs.bytes[platform::kInitRtgs];
  return c;
}

std::map<std::string, uint64_t> PlatformBackend::delta(const std::map<std::string, uint64_t>& before) const {
  auto now = snapshot();
  for (auto& [k, v] : now) {
    auto it = before.find(k);
    if (it != before.end()) v -= it->second;
  }
  return now;
}

uint64_t PlatformBackend::sm_busy_ns() const {
  double ns = 0;
  for (const auto& [name, ks] : soc_.sm.kernel_stats()) ns += ks.busy_ns;
  return uint64_t(ns + 0.5);
}

double PlatformBackend::sm_energy_j() const {
  const auto& c = soc_.cfg.sm;
  double j = 0;
  for (const auto& [name, ks] : soc_.sm.kernel_stats()) {
    double w = c.kernel_power_w;
    if (name == "preprocess") w = c.preprocess_power_w;
    else if (name == "sort") w = c.sort_power_w;
    else if (name == "render" || name == "render_bp" || name == "preprocess_bp") w = c.render_power_w;
    j += ks.busy_ns * 1e-9 * w;
  }
  return j;
}

golden::RasterSettings PlatformBackend::raster_settings() const {
  golden::RasterSettings rs;
  rs.tile = soc_.cfg.tile.size;
  rs.subtile = soc_.cfg.tile.subtile;
  rs.threads = soc_.cfg.sim.threads;
  return rs;
}

void PlatformBackend::charge_gpu_view(platform::SmCluster& sm, const Config& cfg, size_t gaussians, uint64_t keys,
                                      uint64_t fragments, uint64_t bp_entries) {
  const auto& c = cfg.sm;
  sm.compute("preprocess", c.preprocess_ns_per_gaussian * double(gaussians));
  sm.compute("sort", c.sort_ns_per_key * double(keys));
  sm.compute("render", c.render_ns_per_fragment * double(fragments));
  sm.compute("render_bp", c.render_bp_ns_per_fragment * double(bp_entries));
  sm.compute("preprocess_bp", c.preprocess_bp_ns_per_gaussian * double(gaussians));
}

slam::TrackResult PlatformBackend::gpu_track(const slam::TrackRequest& r) {
  put_map(*r.map);
  put_obs(*r.obs);
  slam::TrackResult out;
  const Layout lay = lay_;
  const Config& cfg = soc_.cfg;
  const size_t n = r.map->size();
  const uint64_t store = firmware::store_bytes(n, r.map->sh_degree, r.map->isotropic);
  const uint64_t obs = firmware::observation_bytes(*r.obs);
  run_sm_job("edge-GPU tracking", [&](platform::SmCluster& sm) {
    // The SMs read the map and the observation from shared memory, then iterate Steps 1-5.
    std::vector<uint8_t> buf(std::max(store, obs));
    sm.bus.read(lay.store, buf.data(), store);
    sm.bus.read(lay.obs, buf.data(), obs);
    slam::FunctionalBackend fb(cfg.sim.threads, raster_settings());
    {
      RTGS_HOST_SCOPE("sm.firmware");
      out = fb.track(r);
    }
    for (size_t i = 0; i < out.intersections.size(); ++i) {
      charge_gpu_view(sm, cfg, n, out.intersections[i], out.fragments_visited[i], out.fragments_bp[i]);
      if (r.pruning.enabled && r.active) sm.compute("prune", cfg.sm.prune_ns_per_gaussian * double(n));
    }
    firmware::PoseBlock pb;
    firmware::set_pose_matrix(pb, out.T_cw);
    pb.exp_a = out.exp_a;
    pb.exp_b = out.exp_b;
    sm.bus.write(lay.pose, &pb, sizeof pb);
  });
  out.energy_j = 0;  // the SM energy is the backend's sm_energy_j()
  return out;
}

slam::MapResult PlatformBackend::gpu_map_iteration(slam::MapRequest& r) {
  put_map(*r.map);
  slam::MapResult out;
  const Layout lay = lay_;
  const Config& cfg = soc_.cfg;
  const size_t n = r.map->size();
  const uint64_t store = firmware::store_bytes(n, r.map->sh_degree, r.map->isotropic);
  run_sm_job("edge-GPU mapping", [&](platform::SmCluster& sm) {
    std::vector<uint8_t> buf(store);
    sm.bus.read(lay.store, buf.data(), store);
    for (const auto& v : r.views)  // each view's image (traffic; the maths takes r.views)
      if (v.obs) {
        const uint64_t bytes = std::min<uint64_t>(firmware::observation_bytes(*v.obs), lay.obs_bytes);
        if (buf.size() < bytes) buf.resize(bytes);
        sm.bus.read(lay.obs, buf.data(), bytes);
      }
    slam::FunctionalBackend fb(cfg.sim.threads, raster_settings());
    {
      RTGS_HOST_SCOPE("sm.firmware");
      out = fb.map_iteration(r);
    }
    for (size_t v = 0; v < out.intersections.size(); ++v)
      charge_gpu_view(sm, cfg, n, out.intersections[v], out.fragments_visited[v], out.fragments_bp[v]);
    const auto img = firmware::serialize_store(*r.map);  // the Adam step's write-back
    sm.bus.write(lay.store, img.data(), std::min<uint64_t>(img.size(), lay.block - lay.store));
  });
  return out;
}

slam::TrackResult PlatformBackend::track(const slam::TrackRequest& r) {
  if (!soc_.cfg.tech.offload) return gpu_track(r);
  slam::TrackResult out;
  const auto c0 = snapshot();
  put_map(*r.map);
  put_obs(*r.obs);
  firmware::PoseBlock pb;
  firmware::set_pose_matrix(pb, r.T_init);
  pb.exp_a = r.exp_a;
  pb.exp_b = r.exp_b;
  soc_.mem_write(lay_.pose, &pb, sizeof pb);
  const size_t hist0 = soc_.accel.history().size();
  const double e0 = soc_.accel.energy_joules();
  std::shared_ptr<slam::PruningPolicy> policy;
  if (r.pruning.enabled && r.active) policy = std::make_shared<slam::PruningPolicy>(r.pruning, r.map->size(), r.active->data());
  run_frame(false, uint32_t(r.max_iterations), 0, preprocess_kernels(r.cam, policy, r.dilation_scale));
  if (policy) {
    out.pruned = policy->masked();
    policy->apply_removed(*r.active);
  }
  firmware::PoseBlock done;
  soc_.mem_read(lay_.pose, &done, sizeof done);
  out.T_cw = firmware::pose_matrix(done);
  out.exp_a = done.exp_a;
  out.exp_b = done.exp_b;
  out.iterations = int(done.iterations);
  out.converged = done.converged != 0;
  const auto& h = soc_.accel.history();
  if (h.size() > hist0) {
    out.first_loss = h[hist0].loss;
    out.final_loss = h.back().loss;
  }
  for (size_t i = hist0; i < h.size(); ++i) {
    out.accel_cycles += h[i].cycles.total + h[i].cycles.pose;
    out.intersections.push_back(h[i].intersections);
  }
  out.energy_j = soc_.accel.energy_joules() - e0;
  out.counters = delta(c0);
  // The last render (the host reads it back for the keyframe rules).
  out.n_touched = soc_.accel.last_forward().n_touched;
  out.depth = soc_.accel.last_forward().depth;
  out.opacity = soc_.accel.last_forward().opacity;
  return out;
}

golden::GaussianMap<float> PlatformBackend::insert_gaussians(
    const std::function<golden::GaussianMap<float>()>& kernel, size_t pixels) {
  golden::GaussianMap<float> out;
  const Layout lay = lay_;
  const double ns_per_point = soc_.cfg.sm.insert_ns_per_point, launch_ns = soc_.cfg.sm.launch_us * 1e3;
  run_sm_job("Gaussian insertion", [&, lay, pixels, ns_per_point, launch_ns](platform::SmCluster& sm) {
    // The SMs read the keyframe's colour + depth (the observation block the host placed) ...
    std::vector<uint8_t> obs(std::min<uint64_t>(firmware::observation_bytes(1, int(pixels), true, false), lay.obs_bytes));
    sm.bus.read(lay.obs, obs.data(), obs.size());
    sm.compute("launch", launch_ns);
    {
      RTGS_HOST_SCOPE("sm.firmware");
      out = kernel();
    }
    // ... back-project, sub-sample, KNN scales, and write the new Gaussians' records.
    sm.compute("insert", ns_per_point * double(out.size()));
    const auto img = firmware::serialize_store(out);
    if (img.size() <= lay.grad_bytes) sm.bus.write(lay.grad, img.data(), img.size());
  });
  return out;
}

void PlatformBackend::run_sm_job(const std::string& what, const std::function<void(platform::SmCluster&)>& job) {
  std::string err;
  soc_.sm.launch([&err, job](platform::SmCluster& sm) {
    try {
      job(sm);
    } catch (const std::exception& e) {
      err = e.what();
    }
  });
  host_.bus.sync();
  while (!soc_.sm.idle()) sc_core::wait(soc_.sm.idle_event());
  if (!err.empty()) throw std::runtime_error(what + " on the SMs: " + err);
}

void PlatformBackend::sm_kernel(const std::string& name, const std::function<void()>& kernel, size_t items) {
  const Layout lay = lay_;
  const uint64_t bytes = std::min<uint64_t>(firmware::store_bytes(items, 0, false), lay.block - lay.store);
  const double ns = soc_.cfg.sm.prune_ns_per_gaussian * double(items);
  run_sm_job(name, [&, lay, bytes, ns, name](platform::SmCluster& sm) {
    std::vector<uint8_t> buf(bytes);
    if (bytes) sm.bus.read(lay.store, buf.data(), bytes);  // the map's records in
    {
      RTGS_HOST_SCOPE("sm.firmware");
      kernel();
    }
    sm.compute(name, ns);
    if (bytes) sm.bus.write(lay.store, buf.data(), bytes);  // and out (timing; the host re-puts the data)
  });
}

slam::MapResult PlatformBackend::map_iteration(slam::MapRequest& r) {
  if (!soc_.cfg.tech.offload) return gpu_map_iteration(r);
  slam::MapResult out;
  auto& map = *r.map;
  put_map(map);
  const size_t n = map.size();
  out.n_touched.assign(n, 0);
  out.max_radius.assign(n, 0);
  out.grad_norm_ndc.assign(n, 0.f);
  out.seen.assign(n, 0);
  out.visibility.resize(r.views.size());
  out.pose_grad.assign(r.views.size(), golden::Vec6<float>::Zero());
  out.exp_grad_a.assign(r.views.size(), 0.0f);
  out.exp_grad_b.assign(r.views.size(), 0.0f);
  // The PEs step the host's optimiser (its moments are sliced by the host on prune/append).
  soc_.accel.set_external_adam(r.adam);
  soc_.accel.set_mapping_iteration(r.update_lr ? r.iteration : -1);
  const double e0 = soc_.accel.energy_joules();
  const size_t hist0 = soc_.accel.history().size();
  const auto c0 = snapshot();
  for (size_t v = 0; v < r.views.size(); ++v) {
    const auto& view = r.views[v];
    put_obs(*view.obs);
    firmware::PoseBlock pb;
    firmware::set_pose_matrix(pb, view.cam.T_cw());
    pb.exp_a = view.exp_a;
    pb.exp_b = view.exp_b;
    soc_.mem_write(lay_.pose, &pb, sizeof pb);
    const bool last = v + 1 == r.views.size();
    const uint32_t flags = (last ? 0u : 1u) | (r.isotropic_reg ? 0u : 2u) | (view.want_pose_grad ? 4u : 0u);
    run_frame(true, 1, flags, preprocess_kernels(view.cam, nullptr, 1.0));
    // The view's pose/exposure gradients (keyframe refinement) come back in the pose block.
    firmware::PoseBlock back;
    soc_.mem_read(lay_.pose, &back, sizeof back);
    for (int e = 0; e < 6; ++e) out.pose_grad[v][e] = back.grad_tau[e];
    out.exp_grad_a[v] = back.grad_a;
    out.exp_grad_b[v] = back.grad_b;
    const auto& f = soc_.accel.last_forward();
    const auto& radius = soc_.accel.last_radius();
    const auto& g2 = soc_.accel.last_grad2d();
    auto& vis = out.visibility[v];
    vis.resize(n);
    for (size_t i = 0; i < n; ++i) {
      out.n_touched[i] += f.n_touched[i];
      vis[i] = f.n_touched[i] > 0 ? 1 : 0;
      if (radius[i] > 0) {
        out.max_radius[i] = std::max(out.max_radius[i], radius[i]);
        out.grad_norm_ndc[i] += float(g2.mean2d_ndc(i, view.cam.width, view.cam.height).norm());
        if (out.seen[i] < UINT16_MAX) ++out.seen[i];
      }
    }
  }
  soc_.accel.set_external_adam(nullptr);
  // The updated Gaussians come back from the store the PEs wrote.
  firmware::parse_store_into(soc_.mem_ptr(lay_.store, firmware::store_bytes(n, map.sh_degree, map.isotropic)), map,
                             int64_t(n), soc_.cfg.sim.threads);
  out.loss = soc_.accel.last_mapping_loss();
  for (size_t i = hist0; i < soc_.accel.history().size(); ++i) out.accel_cycles += soc_.accel.history()[i].cycles.total;
  out.energy_j = soc_.accel.energy_joules() - e0;
  out.counters = delta(c0);
  return out;
}

}  // namespace rtgs::soc

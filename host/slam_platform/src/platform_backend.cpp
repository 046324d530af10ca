#include "rtgs/slam/platform_backend.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "rtgs/common/host_profile.hpp"
#include "rtgs/driver/rtgs_driver.h"
#include "rtgs/firmware/formats.hpp"
#include "rtgs/golden/rasterizer.hpp"
#include "rtgs/rtgs_regs.h"
#include "rtgs/slam/functional_backend.hpp"

namespace rtgs::slam {

namespace {
uint32_t cap32(uint64_t v) { return uint32_t(std::min<uint64_t>(v, 0xFFFFFFFFu)); }
constexpr uint64_t kPage = 4096;  // granule of the host's in-place buffer updates
}  // namespace

PlatformBackend::PlatformBackend(const Config& cfg, platform::HostCpu& host, platform::SmCluster& sm, Probe probe)
    : cfg_(cfg), host_(host), sm_(sm), probe_(std::move(probe)), prev_(std::make_shared<firmware::ProjectedBlock>()) {
  // Carve the modelled DRAM (bus address 0) above the protocol area, in 16ths: store 2, optimiser
  // state 4, projected block 4, observation 2, gradient buffer 2, statistics 1, a firmware
  // plug-in's pruning mask 1; the pose block in the driver scratch area.
  const uint64_t base = 0x100000, dram = uint64_t(cfg.dram.size_mb) << 20;
  if (dram < 64ull << 20) throw std::runtime_error("the SLAM run needs dram.size_mb >= 64");
  const uint64_t u = ((dram - base) / 16) & ~0xFFFFFull;
  uint64_t at = base;
  auto carve = [&](uint64_t& addr, uint64_t& bytes, uint64_t units) {
    addr = at;
    bytes = units * u;
    at += bytes;
  };
  carve(lay_.store, lay_.store_bytes, 2);
  carve(lay_.opt, lay_.opt_bytes, 4);
  carve(lay_.block, lay_.block_bytes, 4);
  carve(lay_.obs, lay_.obs_bytes, 2);
  carve(lay_.grad, lay_.grad_bytes, 2);
  carve(lay_.stats, lay_.stats_bytes, 1);
  carve(lay_.mask, lay_.mask_bytes, 1);  // (last: the others' addresses do not depend on it)
  lay_.pose = RTGS_DESC_BASE;
  store_.addr = lay_.store;
  store_.capacity = lay_.store_bytes;
  opt_.addr = lay_.opt;
  opt_.capacity = lay_.opt_bytes;
  obs_.addr = lay_.obs;
  obs_.capacity = lay_.obs_bytes;
  const int rc = rtgs_init(host.port(), uint64_t(cfg.sim.flag_timeout_us * 4e3), uint64_t(cfg.sim.poll_interval_ns));
  if (rc != 0) throw std::runtime_error(fmt::format("rtgs_init: {}", rtgs_strerror(rc)));
  rtgs_set_poll_backoff(uint64_t(cfg.sim.poll_max_interval_ns));
  // The host sleeps on the RTGS interrupt line while a frame runs (a watchdog re-checks STATUS).
  if (const int irc = rtgs_set_interrupts(true, 0); irc != 0)
    throw std::runtime_error(fmt::format("rtgs_set_interrupts: {}", rtgs_strerror(irc)));
}

void PlatformBackend::put(Region& r, uint64_t bytes, const std::function<void(uint8_t*)>& produce, const char* what) {
  if (bytes > r.capacity)
    throw std::runtime_error(fmt::format("{} of {} bytes does not fit its DRAM area of {} bytes; raise dram.size_mb",
                                         what, bytes, r.capacity));
  staging_.resize(bytes);
  produce(staging_.data());
  auto write = [&](uint64_t off, uint64_t len) {
    host_.bus.write_direct(r.addr + off, len, [&](uint8_t* p) { std::memcpy(p, staging_.data() + off, len); });
    host_written_ += len;
  };
  if (r.valid && r.shadow.size() == bytes) {
    // Only the runs of pages that differ from what memory holds.
    auto same = [&](uint64_t off) {
      return std::memcmp(staging_.data() + off, r.shadow.data() + off, std::min(kPage, bytes - off)) == 0;
    };
    for (uint64_t off = 0; off < bytes;) {
      if (same(off)) {
        off += kPage;
        continue;
      }
      uint64_t end = off + kPage;
      while (end < bytes && !same(end)) end += kPage;
      end = std::min(end, bytes);
      write(off, end - off);
      off = end;
    }
  } else if (bytes) {
    write(0, bytes);
  }
  r.shadow.swap(staging_);
  r.valid = true;
}

void PlatformBackend::get(Region& r, uint64_t bytes, const std::function<void(const uint8_t*)>& consume) {
  host_.bus.read_direct(r.addr, bytes, [&](const uint8_t* p) {
    consume(p);
    r.shadow.assign(p, p + bytes);
  });
  r.valid = true;
  host_read_ += bytes;
}

void PlatformBackend::put_map(const golden::GaussianMap<float>& map) {
  const uint64_t bytes = firmware::store_bytes(map.size(), map.sh_degree, map.isotropic);
  put(store_, bytes, [&](uint8_t* p) { firmware::serialize_store_into(map, p, cfg_.sim.threads); },
      fmt::format("the map ({} Gaussians)", map.size()).c_str());
}

void PlatformBackend::put_obs(const golden::Observation<float>& obs) {
  put(obs_, firmware::observation_bytes(obs), [&](uint8_t* p) { firmware::serialize_observation_into(obs, p); },
      "the observation");
}

void PlatformBackend::put_pose(const golden::Mat4<float>& T, float exp_a, float exp_b) {
  firmware::PoseBlock pb;
  firmware::set_pose_matrix(pb, T);
  pb.exp_a = exp_a;
  pb.exp_b = exp_b;
  host_.bus.write(lay_.pose, &pb, sizeof pb);
  host_written_ += sizeof pb;
}

firmware::PoseBlock PlatformBackend::get_pose() {
  firmware::PoseBlock pb;
  host_.bus.read(lay_.pose, &pb, sizeof pb);
  host_read_ += sizeof pb;
  return pb;
}

const firmware::FrameStats& PlatformBackend::read_stats(uint32_t frame, uint32_t seq) {
  firmware::StatsHeader h;
  host_.bus.read(lay_.stats, &h, sizeof h);
  if (h.magic != firmware::kStatsMagic || h.frame_id != frame || h.seq != seq)
    throw std::runtime_error(fmt::format("frame {}: the statistics block holds no record of it (frame {}, seq {})",
                                         frame, h.frame_id, h.seq));
  const uint64_t bytes = firmware::stats_layout(h.records, h.outputs, h.gaussians, int(h.width), int(h.height)).bytes;
  if (bytes > lay_.stats_bytes) throw std::runtime_error("statistics block larger than its DRAM area");
  host_.bus.read_direct(lay_.stats, bytes, [&](const uint8_t* p) { firmware::parse_stats(p, bytes, stats_); });
  host_read_ += sizeof h + bytes;
  return stats_;
}

void PlatformBackend::add_counters(std::map<std::string, uint64_t>& c) const {
  for (const auto& r : stats_.records) {
    c["re_cycles"] += r.re_cycles;
    c["gmu_cycles"] += r.gmu_cycles;
    c["pe_cycles"] += r.pe_cycles;
    c["pose_cycles"] += r.pose_cycles;
    c["memory_cycles"] += r.memory_stall_cycles;
    c["fragments"] += r.fragments_visited;
  }
}

std::map<std::string, uint64_t> PlatformBackend::probe_delta(const std::map<std::string, uint64_t>& before) const {
  std::map<std::string, uint64_t> now;
  if (probe_) now = probe_();
  // Both maps in key order: one merged walk.
  auto it = before.begin();
  for (auto& [k, v] : now) {
    while (it != before.end() && it->first < k) ++it;
    if (it == before.end()) break;
    if (it->first == k) v -= it->second;
  }
  return now;
}

firmware::FrameKernels PlatformBackend::preprocess_kernels(const golden::Camera<float>& cam,
                                                           std::shared_ptr<PruningPolicy> policy,
                                                           double dilation_scale, bool keyframe) {
  golden::RasterSettings rs = raster_settings();
  rs.dilation *= dilation_scale;  // reduced-resolution tracking keeps the blur in scene units
  firmware::FrameKernels k;
  auto prev = prev_;
  const Layout lay = lay_;
  // Steps 1-2 on the SMs for the pose the Pose Unit left in the pose block. With adaptive
  // pruning the policy decides the render mask and when the tile lists are re-sorted (reused
  // in between); without it every iteration re-sorts (MonoGS).
  if (firmware_) {
    if (policy)  // (track() hands a plug-in its own pruning, or refuses the run before it starts)
      throw std::runtime_error(firmware_->describe() + ": a host pruning policy cannot run with a plug-in");
    return plugin_kernels(cam, rs, keyframe, 0);
  }
  k.preprocess = [prev, lay, cam, rs, policy, ahead = ahead_](platform::SmCluster& sm, unsigned) {
    firmware::PoseBlock pb;
    sm.bus.read(lay.pose, &pb, sizeof pb);
    auto c = cam;
    c.set_T_cw(firmware::pose_matrix(pb));
    bool resort = true;
    const uint8_t* mask = nullptr;
    std::function<void(golden::Projected<float>&)> observe;
    if (policy) {
      resort = policy->begin_iteration();
      mask = policy->preprocess_mask();
      observe = [&policy](golden::Projected<float>& p) { policy->observe_projection(p); };
    }
    firmware::kernel_preprocess(sm, lay.store, c, rs, mask, resort, *prev, lay.block, observe, ahead);
  };
  if (policy) {
    const double prune_ns = cfg_.sm.prune_ns_per_gaussian;
    // Pruning on the SMs after gradient_ready: the PEs' scores from the gradient buffer.
    k.prune = [prev, lay, policy, prune_ns](platform::SmCluster& sm, unsigned) {
      const size_t n = policy->gaussians();
      std::vector<float> scores(n);
      if (n) sm.bus.read(lay.grad, scores.data(), n * 4);
      {
        RTGS_HOST_SCOPE("sm.firmware");
        policy->end_iteration(scores.data(), prev->proj.radius.data());
      }
      sm.compute("prune", prune_ns * double(n));
    };
  }
  return k;
}

firmware::FrameKernels PlatformBackend::plugin_kernels(const golden::Camera<float>& cam, const golden::RasterSettings& rs,
                                                       bool keyframe, size_t prune_n) {
  firmware::FrameKernels k;
  auto prev = prev_;
  const Layout lay = lay_;
  const auto fw = firmware_;
  auto frame_of = [lay, cam, rs, keyframe, prune_n, frame = frame_counter_](const firmware::PoseBlock& pb) {
    rtgs_sm_frame f{};
    f.frame_id = frame;
    f.keyframe = keyframe ? 1u : 0u;
    f.store_addr = lay.store;
    f.block_addr = lay.block;
    f.block_bytes = lay.block_bytes;
    f.pose_addr = lay.pose;
    f.width = uint32_t(cam.width);
    f.height = uint32_t(cam.height);
    f.fx = cam.fx; f.fy = cam.fy; f.cx = cam.cx; f.cy = cam.cy;
    std::copy(std::begin(pb.T_cw), std::end(pb.T_cw), f.T_cw);
    f.dilation = float(rs.dilation);
    if (prune_n) {
      f.mask_addr = lay.mask;
      f.score_addr = lay.grad;
      f.gaussians = uint32_t(prune_n);
    }
    return f;
  };
  // The plug-in's Steps 1-2 for the pose in the pose block; its preprocess_builtin is ours (with
  // the plug-in's render mask from shared memory when it prunes).
  k.preprocess = [prev, lay, cam, rs, fw, frame_of, prune_n, ahead = ahead_](platform::SmCluster& sm, unsigned it) {
    firmware::PoseBlock pb;
    sm.bus.read(lay.pose, &pb, sizeof pb);
    auto c = cam;
    c.set_T_cw(firmware::pose_matrix(pb));
    const rtgs_sm_frame f = frame_of(pb);
    firmware::PluginContext ctx(sm, *fw, nullptr, [&](uint32_t) {
      std::vector<uint8_t> mask(prune_n);
      if (prune_n) sm.bus.read(lay.mask, mask.data(), prune_n);
      firmware::kernel_preprocess(sm, lay.store, c, rs, prune_n ? mask.data() : nullptr, /*resort=*/true, *prev,
                                  lay.block, {}, ahead);
    });
    if (const int rc = fw->abi().preprocess(ctx.api(), &f, it); rc != 0)
      throw std::runtime_error(fmt::format("{}: preprocess returned {} in frame {} iteration {}", fw->describe(), rc,
                                           f.frame_id, it));
  };
  if (prune_n)  // after gradient_ready: the plug-in reads the PEs' scores and keeps its mask
    k.prune = [lay, fw, frame_of](platform::SmCluster& sm, unsigned it) {
      firmware::PoseBlock pb;
      sm.bus.read(lay.pose, &pb, sizeof pb);
      const rtgs_sm_frame f = frame_of(pb);
      firmware::PluginContext ctx(sm, *fw, nullptr, {});
      if (const int rc = fw->abi().prune(ctx.api(), &f, it); rc != 0)
        throw std::runtime_error(fmt::format("{}: prune returned {} in frame {} iteration {}", fw->describe(), rc,
                                             f.frame_id, it));
    };
  return k;
}

std::pair<uint32_t, uint32_t> PlatformBackend::run_frame(bool keyframe, uint32_t iterations, uint32_t map_flags,
                                                         const firmware::FrameKernels& k, bool optimizer) {
  rtgs_frame_config fc{cap32(lay_.block_bytes), cap32(lay_.obs_bytes), cap32(lay_.grad_bytes), iterations,
                       firmware::tech_mask(cfg_), 0, map_flags, k.prune ? 0u : 1u};  // no prune kernel: no scores
  rtgs_set_frame_config(&fc);
  rtgs_buffers bufs{lay_.stats, cap32(lay_.stats_bytes), optimizer ? lay_.opt : 0, optimizer ? cap32(lay_.opt_bytes) : 0};
  rtgs_set_buffers(&bufs);
  const uint32_t frame = frame_counter_++;
  const uint32_t seq = rtgs_next_seq();
  auto p = firmware::SmFrameParams::make(cfg_, seq, frame, keyframe);
  std::string sm_error;
  sm_.launch([p, k, &sm_error](platform::SmCluster& sm) { sm_error = firmware::sm_run_frame(sm, p, k).error; });
  int rc = RTGS_execute(int(frame), keyframe, reinterpret_cast<void*>(lay_.block), reinterpret_cast<void*>(lay_.obs),
                        reinterpret_cast<void*>(lay_.grad), reinterpret_cast<void*>(lay_.pose));
  if (rc == 0) rc = RTGS_check_status(int(frame), true);
  host_.bus.sync();
  while (!sm_.idle()) sc_core::wait(sm_.idle_event());
  if (rc != RTGS_IDLE) {
    uint64_t addr = 0;
    const uint32_t code = rtgs_last_error(&addr);
    if (rc == RTGS_ERR_TIMEOUT && code == RTGS_ERRCODE_NONE)  // the driver gave up; the device saw nothing wrong
      throw std::runtime_error(fmt::format(
          "frame {}: the driver timed out: no progress within {} us of simulated time (4 x sim.flag_timeout_us) and "
          "no device error; is sim.flag_timeout_us ({} us) shorter than an iteration of the frame?{}",
          frame, 4 * cfg_.sim.flag_timeout_us, cfg_.sim.flag_timeout_us, sm_error.empty() ? "" : " SM: " + sm_error));
    throw std::runtime_error(fmt::format("frame {}: driver '{}' (device error code {}, address 0x{:x}){}", frame,
                                         rtgs_strerror(rc), code, addr, sm_error.empty() ? "" : "; SM: " + sm_error));
  }
  if (!sm_error.empty())  // the device finished the frame; the SMs' side of the handshake failed
    throw std::runtime_error(fmt::format("frame {}: SM firmware: {} (the device reported the frame done)", frame, sm_error));
  return {frame, seq};
}

uint64_t PlatformBackend::sm_busy_ns() const {
  double ns = 0;
  for (const auto& [name, ks] : sm_.kernel_stats()) ns += ks.busy_ns;
  return uint64_t(ns + 0.5);
}

double PlatformBackend::sm_energy_j() const {
  const auto& c = cfg_.sm;
  double j = 0;
  for (const auto& [name, ks] : sm_.kernel_stats()) {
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
  rs.tile = cfg_.tile.size;
  rs.subtile = cfg_.tile.subtile;
  rs.threads = cfg_.sim.threads;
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

TrackResult PlatformBackend::gpu_track(const TrackRequest& r) {
  const auto p0 = probe_delta({});  // the frame's simulated time and traffic (no unit runs)
  put_map(*r.map);
  put_obs(*r.obs);
  TrackResult out;
  const Layout lay = lay_;
  const Config& cfg = cfg_;
  const size_t n = r.map->size();
  const uint64_t store = firmware::store_bytes(n, r.map->sh_degree, r.map->isotropic);
  const uint64_t obs = firmware::observation_bytes(*r.obs);
  run_sm_job("edge-GPU tracking", [&](platform::SmCluster& sm) {
    // The SMs read the map and the observation from shared memory, then iterate Steps 1-5.
    std::vector<uint8_t> buf(std::max(store, obs));
    sm.bus.read(lay.store, buf.data(), store);
    sm.bus.read(lay.obs, buf.data(), obs);
    FunctionalBackend fb(cfg.sim.threads, raster_settings());
    {
      RTGS_HOST_SCOPE("sm.firmware");
      out = fb.track(r);
    }
    for (size_t i = 0; i < out.intersections.size(); ++i) {
      charge_gpu_view(sm, cfg, n, out.intersections[i], out.work[i].visited, out.fragments_bp[i]);
      if (r.pruning.enabled && r.active) sm.compute("prune", cfg.sm.prune_ns_per_gaussian * double(n));
    }
    firmware::PoseBlock pb;
    firmware::set_pose_matrix(pb, out.T_cw);
    pb.exp_a = out.exp_a;
    pb.exp_b = out.exp_b;
    sm.bus.write(lay.pose, &pb, sizeof pb);
  });
  out.energy_j = 0;  // the SM energy is the backend's sm_energy_j()
  out.counters = probe_delta(p0);
  return out;
}

MapResult PlatformBackend::gpu_map_iteration(MapRequest& r) {
  const auto p0 = probe_delta({});
  put_map(*r.map);
  MapResult out;
  const Layout lay = lay_;
  const Config& cfg = cfg_;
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
    FunctionalBackend fb(cfg.sim.threads, raster_settings());
    {
      RTGS_HOST_SCOPE("sm.firmware");
      out = fb.map_iteration(r);
    }
    for (size_t v = 0; v < out.intersections.size(); ++v)
      charge_gpu_view(sm, cfg, n, out.intersections[v], out.fragments_visited[v], out.fragments_bp[v]);
    const auto img = firmware::serialize_store(*r.map);  // the Adam step's write-back
    sm.bus.write(lay.store, img.data(), std::min<uint64_t>(img.size(), lay.store_bytes));
  });
  store_.valid = false;  // the SMs rewrote the store
  out.counters = probe_delta(p0);
  return out;
}

golden::GaussianMap<float> PlatformBackend::insert_gaussians(
    const std::function<golden::GaussianMap<float>()>& kernel, size_t pixels, const InsertionInfo& info) {
  golden::GaussianMap<float> out;
  const Layout lay = lay_;
  const double ns_per_point = cfg_.sm.insert_ns_per_point, launch_ns = cfg_.sm.launch_us * 1e3;
  if (firmware_ && firmware_->abi().insert) {
    // The plug-in's insertion: it writes the new Gaussians as a store image into the gradient
    // buffer (free between frames); the host reads them from there. Its insert_builtin is ours.
    const auto fw = firmware_;
    run_sm_job("Gaussian insertion (" + fw->describe() + ")", [&](platform::SmCluster& sm) {
      firmware::PluginContext ctx(sm, *fw, nullptr, {}, [&] {
        std::vector<uint8_t> obs(std::min<uint64_t>(firmware::observation_bytes(1, int(pixels), true, false), lay.obs_bytes));
        sm.bus.read(lay.obs, obs.data(), obs.size());
        sm.compute("launch", launch_ns);
        golden::GaussianMap<float> g;
        {
          RTGS_HOST_SCOPE("sm.firmware");
          g = kernel();
        }
        sm.compute("insert", ns_per_point * double(g.size()));
        const auto img = firmware::serialize_store(g);
        if (img.size() > lay.grad_bytes)
          throw std::runtime_error(fmt::format("{} new Gaussians do not fit the {} bytes for them", g.size(), lay.grad_bytes));
        sm.bus.write(lay.grad, img.data(), img.size());
      });
      rtgs_fw_insert in{};
      in.obs_addr = lay.obs;
      in.out_addr = lay.grad;
      in.out_bytes = lay.grad_bytes;
      in.width = uint32_t(info.cam.width);
      in.height = uint32_t(info.cam.height);
      in.fx = info.cam.fx; in.fy = info.cam.fy; in.cx = info.cam.cx; in.cy = info.cam.cy;
      const auto T = info.cam.T_cw();
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) in.T_cw[r * 4 + c] = T(r, c);
      in.exp_a = info.exp_a;
      in.exp_b = info.exp_b;
      in.downsample = uint32_t(std::max(1, info.downsample));
      in.point_size = float(info.point_size);
      in.sh_degree = uint32_t(info.sh_degree);
      in.isotropic = info.isotropic ? 1u : 0u;
      if (const int rc = fw->abi().insert(ctx.api(), &in); rc != 0)
        throw std::runtime_error(fmt::format("insert returned {}", rc));
      // The new Gaussians as the plug-in left them (a store image of the map's layout).
      rtgs_store_header h{};
      sm.bus.read(lay.grad, &h, sizeof h);
      if (h.magic != RTGS_STORE_HEADER_MAGIC || h.sh_degree != in.sh_degree || h.isotropic != in.isotropic)
        throw std::runtime_error(fmt::format("insert left no Gaussian store of the map's layout at 0x{:x} (magic 0x{:08x}, "
                                             "SH degree {}, isotropic {})", lay.grad, h.magic, h.sh_degree, h.isotropic));
      const uint64_t bytes = firmware::store_bytes(h.n, int(h.sh_degree), h.isotropic != 0);
      if (bytes > lay.grad_bytes)
        throw std::runtime_error(fmt::format("insert's store of {} Gaussians overruns the {} bytes given", h.n, lay.grad_bytes));
      std::vector<uint8_t> img(bytes);
      sm.bus.read(lay.grad, img.data(), bytes);
      out.sh_degree = int(h.sh_degree);
      out.isotropic = h.isotropic != 0;
      firmware::parse_store_into(img.data(), out, int64_t(h.n));
    });
    return out;
  }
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
  sm_.launch([&err, job](platform::SmCluster& sm) {
    try {
      job(sm);
    } catch (const std::exception& e) {
      err = e.what();
    }
  });
  host_.bus.sync();
  while (!sm_.idle()) sc_core::wait(sm_.idle_event());
  if (!err.empty()) throw std::runtime_error(what + " on the SMs: " + err);
}

void PlatformBackend::sm_kernel(const std::string& name, const std::function<void()>& kernel, size_t items) {
  const Layout lay = lay_;
  const uint64_t bytes = std::min<uint64_t>(firmware::store_bytes(items, 0, false), lay.store_bytes);
  const double ns = cfg_.sm.prune_ns_per_gaussian * double(items);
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

TrackResult PlatformBackend::track(const TrackRequest& r) {
  if (!cfg_.tech.offload) return gpu_track(r);
  TrackResult out;
  const auto p0 = probe_delta({});
  put_map(*r.map);
  put_obs(*r.obs);
  put_pose(r.T_init, r.exp_a, r.exp_b);
  std::shared_ptr<PruningPolicy> policy;
  const bool pruning = r.pruning.enabled && r.active;
  const size_t n = r.map->size();
  firmware::FrameKernels kernels;
  if (firmware_ && pruning) {  // the plug-in prunes: its render mask lives in shared memory
    if (!firmware_->abi().prune)
      throw std::runtime_error(firmware_->describe() + " has no prune callback for a frame with adaptive pruning");
    if (n > lay_.mask_bytes) throw std::runtime_error(fmt::format("{} Gaussians overflow the pruning mask's area", n));
    host_.bus.write(lay_.mask, r.active->data(), n);
    golden::RasterSettings rs = raster_settings();
    rs.dilation *= r.dilation_scale;
    kernels = plugin_kernels(r.cam, rs, false, n);
  } else {
    if (pruning) policy = std::make_shared<PruningPolicy>(r.pruning, n, r.active->data());
    kernels = preprocess_kernels(r.cam, policy, r.dilation_scale, false);
  }
  const auto [frame, seq] = run_frame(false, uint32_t(r.max_iterations), 0, kernels, false);
  if (policy) {
    out.pruned = policy->masked();
    policy->apply_removed(*r.active);
  } else if (firmware_ && pruning) {  // what the plug-in's mask took out of the working set
    std::vector<uint8_t> mask(n);
    host_.bus.read(lay_.mask, mask.data(), n);
    size_t pruned = 0;
    for (size_t i = 0; i < n; ++i)
      if ((*r.active)[i] && !mask[i]) {
        (*r.active)[i] = 0;
        ++pruned;
      }
    out.pruned = pruned;
  }
  const firmware::PoseBlock done = get_pose();
  out.T_cw = firmware::pose_matrix(done);
  out.exp_a = done.exp_a;
  out.exp_b = done.exp_b;
  out.iterations = int(done.iterations);
  out.converged = done.converged != 0;
  // Everything else from the statistics block the units wrote.
  const auto& fs = read_stats(frame, seq);
  if (!fs.records.empty()) {
    out.first_loss = fs.records.front().loss;
    out.final_loss = fs.records.back().loss;
  }
  for (const auto& rec : fs.records) {
    out.accel_cycles += rec.cycles;
    out.intersections.push_back(rec.intersections);
    out.work.push_back({rec.fragments_visited, rec.fragments_blended, rec.pixels, rec.early_terminated});
  }
  out.energy_j = fs.header.energy_j;
  out.counters = probe_delta(p0);
  add_counters(out.counters);
  // The last render (the host's keyframe rules).
  out.n_touched = fs.n_touched;
  const int w = int(fs.header.width), h = int(fs.header.height);
  out.depth = golden::Image<float>(w, h, 1);
  out.opacity = golden::Image<float>(w, h, 1);
  out.depth.data = fs.depth;
  out.opacity.data = fs.opacity;
  return out;
}

MapResult PlatformBackend::map_iteration(MapRequest& r) {
  if (!cfg_.tech.offload) return gpu_map_iteration(r);
  if (!r.map || !r.adam) throw std::invalid_argument("PlatformBackend::map_iteration: map and adam are required");
  MapResult out;
  auto& map = *r.map;
  const size_t n = map.size();
  const auto p0 = probe_delta({});
  put_map(map);
  // The Gaussians' optimiser state: the PEs read and write it in shared memory.
  put(opt_, firmware::optimizer_bytes(n, map.sh_degree, map.isotropic),
      [&](uint8_t* p) { firmware::serialize_optimizer_into(*r.adam, map, p, cfg_.sim.threads); },
      "the optimiser state");
  out.reset(n, r.views.size());
  std::map<std::string, uint64_t> unit_counters;
  for (size_t v = 0; v < r.views.size(); ++v) {
    const auto& view = r.views[v];
    put_obs(*view.obs);
    put_pose(view.cam.T_cw(), view.exp_a, view.exp_b);
    const bool last = v + 1 == r.views.size();
    const uint32_t flags = (last ? 0u : 1u) | (r.isotropic_reg ? 0u : 2u) | (view.want_pose_grad ? 4u : 0u);
    const auto [frame, seq] = run_frame(true, 1, flags, preprocess_kernels(view.cam, nullptr, 1.0, true), true);
    // The view's pose/exposure gradients (keyframe refinement) come back in the pose block.
    const firmware::PoseBlock back = get_pose();
    for (int e = 0; e < 6; ++e) out.pose_grad[v][e] = back.grad_tau[e];
    out.exp_grad_a[v] = back.grad_a;
    out.exp_grad_b[v] = back.grad_b;
    // Visibility and densification statistics from the statistics block.
    const auto& fs = read_stats(frame, seq);
    if (fs.n_touched.size() != n || fs.radius.size() != n || fs.grad2d_norm.size() != n)
      throw std::runtime_error(fmt::format("mapping view {}: the statistics block describes {} Gaussians, the map has {}",
                                           v, fs.header.gaussians, n));
    auto& vis = out.visibility[v];
    vis.resize(n);
    for (size_t i = 0; i < n; ++i) {
      out.n_touched[i] += fs.n_touched[i];
      vis[i] = fs.n_touched[i] > 0 ? 1 : 0;
      if (fs.radius[i] > 0) {
        out.max_radius[i] = std::max(out.max_radius[i], fs.radius[i]);
        out.grad_norm_ndc[i] += fs.grad2d_norm[i];
        if (out.seen[i] < UINT16_MAX) ++out.seen[i];
      }
    }
    for (const auto& rec : fs.records) out.accel_cycles += rec.cycles;
    out.energy_j += fs.header.energy_j;
    add_counters(unit_counters);
    if (last) out.loss = fs.header.frame_loss;
  }
  // The updated Gaussians and their optimiser state come back from shared memory.
  get(store_, firmware::store_bytes(n, map.sh_degree, map.isotropic),
      [&](const uint8_t* p) { firmware::parse_store_into(p, map, int64_t(n), cfg_.sim.threads); });
  const uint64_t ob = firmware::optimizer_bytes(n, map.sh_degree, map.isotropic);
  get(opt_, ob, [&](const uint8_t* p) { firmware::parse_optimizer_into(p, ob, map, *r.adam, cfg_.sim.threads); });
  if (r.update_lr) r.adam->update_position_lr(r.iteration);  // MonoGS: for the next step
  out.counters = probe_delta(p0);
  for (const auto& [k, v] : unit_counters) out.counters[k] += v;
  return out;
}

}  // namespace rtgs::slam

// The MonoGS single-thread SLAM loop with the RTGS algorithm (see slam.hpp).
//
// MonoGS details followed (math doc §9): constant-pose tracking model, exposure re-estimated
// from 0 per frame, median depth over rendered depth > 0 and opacity > 0.95, covisibility IoU
// from n_touched > 0, translation × median depth rules, add_to_window (overlap-coefficient drop,
// DSO-style distance drop), keyframe depth with invalid-RGB pixels zeroed for the insertion,
// insertion over the whole frame regardless of coverage, one global backend iteration counter
// (init iterations + mapping iterations + visibility passes, incremented before use), position
// lr set from the counter after each mapping step (not during init), random extra views drawn
// from the keyframes outside the window (2 distinct ones, uniform), keyframe optimiser (fresh per
// keyframe) over the newest pose_window window poses (lr 0.5 × tracking) and every window
// keyframe's exposure (frame 0 excluded), densification statistics reset on every append.
//
// Simplifications / deviations (documented):
//   * The Backend performs the Gaussian Adam step inside map_iteration; densify_and_prune and
//     the opacity resets run on the host right after it. MonoGS densifies before the step and
//     then skips that step for the replaced tensors (their grads are gone), so on the (rare)
//     densification / reset iterations the map here gets one more Adam step.
//   * The visibility pass after mapping (and after the initialisation) is a forward-only golden
//     render of each window keyframe on the host (no backend call; MonoGS's pass also runs a
//     backward whose grads leak into the next step — not reproduced). It still increments the
//     iteration counter as MonoGS.
//   * Random subsampling of insertion points, split noise and the extra mapping views use the
//     project's own seeded generator (rng.hpp), not Open3D's / torch's.
//   * Exact 3-NN (k-d tree) instead of simple-knn's approximate Morton-box search.
//   * Only the single-thread schedule (no multi-process timing effects); TUM's global-median
//     edge mask is used for every dataset (Replica's block mode is not selected).
//   * The colour refinement of §9.13 (--eval after_opt) is not run.
// RTGS specifics:
//   * Keyframes (slam.keyframe_policy): interval (default) — every kf_interval-th frame, known
//     before tracking (full resolution, no pruning); covisibility — MonoGS's rule after tracking.
//   * Dynamic downsampling: the resolution is scheduled from the number of non-keyframes since
//     the newest keyframe. With the covisibility policy a frame that turns out to be a keyframe
//     after reduced-resolution (or pruned) tracking is re-tracked at full resolution without
//     pruning from the tracked pose and exposure before mapping; its keyframe decision itself
//     used the reduced-resolution result (the paper reuses keyframe identification), and the
//     pruning of the first pass is discarded.
//   * Reduced frames (algo.downsample_mode, docs/slam.md): subsample (default) renders and
//     compares a strided subset of the full-resolution pixels (subsample_camera, dilation / t²);
//     area and raster render at the reduced size against an area-averaged observation.
//   * Area mode, reduced-resolution rendering of the full-resolution map (first tracking pass
//     of a downsampled frame): intrinsics fx·s, cx·s (render_camera_scaled: the rasterizer's
//     effective principal point is cx − 0.5, so Camera::scaled_to on cx would shift the render
//     by 0.5·(1/s − 1) full-resolution pixels) and the EWA dilation scaled by (w/W)(h/H)
//     (TrackRequest::dilation_scale), so the reduced render samples the same continuous image as
//     the full-resolution render. Measured on the synthetic scene (160x120 map after 1050 init
//     iterations, tracking frame 0 from its GT pose): camera-centre error at 40x30 / 57x42 /
//     80x60 = 5.7 / 2.5 / 1.2 cm with the unscaled 0.3 px² dilation, 0.30 / 0.30 / 0.15 cm
//     scaled (Camera::scaled_to + scaled dilation: 0.72 / 0.59 / 0.22 cm, rotation 3-4x worse).
//   * Adaptive pruning during non-keyframe tracking (PruningPolicy). prune_scope tracking
//     (default): the pruned Gaussians leave the tracking working set, which every keyframe
//     resets to the whole map — MonoGS's frontend tracks on its own copy of the map, replaced
//     by the backend's at each keyframe's sync, so tracking never thins the map mapping
//     optimises; the keyframe covisibility test then ignores Gaussians outside the working set
//     on both sides. prune_scope map (ablation) deletes them from the map (map, Gaussian Adam,
//     statistics, keyframe visibilities compacted). Only frames that end as non-keyframes
//     commit their pruning.
//   * Pruning cap (algo.prune_cap_base): inview (default) — at most prune_cap of the frame's
//     in-view Gaussians of the whole map is pruned, those pruned on earlier frames since the
//     keyframe included, so the cap does not compound; keyframe — a budget of prune_cap of the
//     map after the newest keyframe until the next one; frame — prune_cap of each frame's
//     working set (compounds: 0.5^k of the view after k pruned frames).
//   * A TrackRequest's starting exposure is 0 (MonoGS); the keyframe refinement starts from the
//     first pass's exposure. FrameRecord::width/height is the first pass's resolution.
#include "rtgs/slam/slam.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "rtgs/dataset/errors.hpp"
#include "rtgs/golden/adam.hpp"
#include "rtgs/golden/image_metrics.hpp"
#include "rtgs/golden/se3.hpp"
#include "rtgs/golden/tracking.hpp"
#include "rtgs/slam/downsampling.hpp"
#include "rtgs/slam/keyframes.hpp"
#include "rtgs/slam/map_ops.hpp"
#include "rtgs/slam/rng.hpp"

namespace rtgs::slam {

using golden::GaussianMap;
using Mat4f = golden::Mat4<float>;
using Mat4d = golden::Mat4<double>;
using Cam = golden::Camera<float>;

namespace {

constexpr long kInitDensifyEvery = 100;   // init_gaussian_update
constexpr long kInitOpacityReset = 500;   // init_gaussian_reset (= densify_from_iter)
constexpr double kInitMinOpacity = 0.005; // init_gaussian_th
constexpr double kInitExtentFactor = 30;  // init_gaussian_extent
constexpr long kUpdateEvery = 150;        // gaussian_update_every
constexpr long kUpdateOffset = 50;        // gaussian_update_offset
constexpr double kMapMinOpacity = 0.7;    // gaussian_th
constexpr double kCamerasExtent = 6.0;    // cameras_extent (× gaussian_extent 1.0)
constexpr long kOpacityResetEvery = 2001; // gaussian_reset
constexpr double kSizeThreshold = 20;     // size_threshold
constexpr double kGradThreshold = 0.0002; // densify_grad_threshold

Mat4d to_d(const Mat4f& T) { return T.cast<double>(); }

Cam with_pose(Cam c, const Mat4f& T) {
  c.set_T_cw(T);
  return c;
}

std::vector<uint8_t> visible_of(const std::vector<uint32_t>& n_touched) {
  std::vector<uint8_t> v(n_touched.size());
  for (size_t i = 0; i < v.size(); ++i) v[i] = n_touched[i] > 0 ? 1 : 0;
  return v;
}

}  // namespace

struct Keyframe {
  int frame = 0;
  Mat4f T_cw = Mat4f::Identity();
  float exp_a = 0, exp_b = 0;
  golden::Observation<float> obs;  // full resolution colour + raw depth, no edge mask
  std::vector<uint8_t> vis;        // occlusion-aware visibility (n_touched > 0)
  golden::VectorAdam<float> adam;  // keyframe optimiser [rho, theta, a, b]
};

struct Slam::Impl {
  Config cfg;
  Backend& be;
  SlamOptions opt;
  golden::RasterSettings rs;
  golden::AdamConfig acfg;
  KeyframeParams kp;
  DownsampleSchedule sched;
  PruningParams pruning;
  bool scope_map = false;          // algo.prune_scope = map
  bool scope_frame = false;        // algo.prune_scope = frame
  bool cap_from_keyframe = false;  // algo.prune_cap_base = keyframe
  bool kf_by_interval = false;     // slam.keyframe_policy = interval
  DownsampleMode ds_mode = DownsampleMode::area;
  size_t kf_ref = 0;              // map size after the newest keyframe
  uint64_t pruned_since_kf = 0;   // Gaussians pruned since then

  GaussianMap<float> map;
  golden::GaussianAdam<float> adam;
  DensifyStats stats;
  Rng rng;
  long iteration_count = 0;
  std::map<int, Keyframe> kfs;
  std::vector<int> window;   // newest first
  std::vector<int> kf_list;  // creation order
  std::vector<Mat4f> poses;  // current estimate per processed frame
  std::vector<uint8_t> active;  // tracking working set (prune_scope tracking)
  Cam cam0;                  // full-resolution intrinsics, identity pose
  bool ran = false;

  Impl(const Config& c, Backend& b, SlamOptions o) : cfg(c), be(b), opt(std::move(o)) {
    rs = opt.raster;
    rs.threads = std::max(1, opt.threads);
    acfg.lr_xyz_init = cfg.gs.lr_xyz_init;
    acfg.lr_xyz_final = cfg.gs.lr_xyz_final;
    acfg.lr_xyz_steps = cfg.gs.lr_xyz_steps;
    acfg.lr_f_dc = cfg.gs.lr_f_dc;
    acfg.lr_f_rest = cfg.gs.lr_f_rest;
    acfg.lr_opacity = cfg.gs.lr_opacity;
    acfg.lr_scaling = cfg.gs.lr_scaling;
    acfg.lr_rotation = cfg.gs.lr_rotation;
    kp.kf_interval = cfg.slam.kf_interval;
    kp.window_size = cfg.slam.window_size;
    kp.kf_translation = cfg.slam.kf_translation;
    kp.kf_min_translation = cfg.slam.kf_min_translation;
    kp.kf_overlap = cfg.slam.kf_overlap;
    kp.kf_cutoff = cfg.slam.kf_cutoff;
    sched.enabled = cfg.algo.dynamic_downsampling;
    sched.m = cfg.algo.downsample_m;
    sched.start = cfg.algo.downsample_start;
    sched.max_divisor = cfg.algo.downsample_max;
    pruning.enabled = cfg.algo.adaptive_pruning;
    pruning.lambda = cfg.algo.prune_lambda;
    pruning.k0 = cfg.algo.prune_k0;
    pruning.change_threshold = cfg.algo.prune_change_threshold;
    pruning.fraction = cfg.algo.prune_fraction;
    pruning.cap = cfg.algo.prune_cap;
    pruning.cap_in_view = cfg.algo.prune_cap_base == "inview";
    pruning.compound_k = cfg.algo.prune_k_rule != "from_k0";
    scope_map = cfg.algo.prune_scope == "map";
    scope_frame = cfg.algo.prune_scope == "frame";
    cap_from_keyframe = cfg.algo.prune_cap_base == "keyframe";
    kf_by_interval = cfg.slam.keyframe_policy == "interval";
    ds_mode = downsample_mode_from(cfg.algo.downsample_mode);
    rng.reseed(uint64_t(cfg.slam.seed));
    map.sh_degree = cfg.gs.sh_degree;
    map.isotropic = cfg.gs.isotropic;
    adam = golden::GaussianAdam<float>(acfg);
  }

  golden::TrackingLossConfig track_loss() const {
    golden::TrackingLossConfig l;
    l.alpha = cfg.slam.alpha;
    l.rgb_boundary_threshold = cfg.slam.rgb_boundary_threshold;
    return l;
  }
  golden::MappingLossConfig map_loss(bool exposure) const {
    golden::MappingLossConfig l;
    l.alpha = cfg.slam.alpha;
    l.rgb_boundary_threshold = cfg.slam.rgb_boundary_threshold;
    l.use_exposure = exposure;
    return l;
  }

  // Carries every per-Gaussian array of the Slam through a change of the map.
  void apply_origin(const std::vector<int64_t>& origin) {
    for (auto& [id, kf] : kfs) kf.vis = remap(kf.vis, origin, uint8_t(0));
    active = remap(active, origin, uint8_t(1));
  }

  void insert_gaussians(const Keyframe& kf, bool init) {
    InsertionParams ip;
    ip.downsample = init ? cfg.slam.pcd_downsample_init : cfg.slam.pcd_downsample;
    ip.point_size = cfg.slam.point_size;
    ip.sh_degree = cfg.gs.sh_degree;
    ip.isotropic = cfg.gs.isotropic;
    const golden::Image<float> depth = keyframe_depth(kf.obs.color, kf.obs.depth, cfg.slam.rgb_boundary_threshold);
    Backend::InsertionInfo info;
    info.cam = with_pose(cam0, kf.T_cw);
    info.exp_a = kf.exp_a;
    info.exp_b = kf.exp_b;
    info.downsample = ip.downsample;
    info.point_size = ip.point_size;
    info.sh_degree = ip.sh_degree;
    info.isotropic = ip.isotropic;
    GaussianMap<float> g = be.insert_gaussians(
        [&] { return gaussians_from_rgbd(kf.obs.color, depth, info.cam, kf.exp_a, kf.exp_b, ip, rng); },
        kf.obs.color.pixels(), info);
    map.append(g);
    adam.append(g.size());
    stats.reset(map.size());
    active.resize(map.size(), 1);
  }

  static void add_work(FrameRecord& rec, const TrackResult& t) {
    for (const RenderWork& w : t.work) {
      rec.work.visited += w.visited;
      rec.work.blended += w.blended;
      rec.work.pixels += w.pixels;
      rec.work.terminated += w.terminated;
    }
  }
  static void add_bp(FrameRecord& rec, const TrackResult& t) {
    if (t.fragments_bp.empty()) return;
    if (rec.fragments_bp < 0) rec.fragments_bp = 0;
    for (uint64_t x : t.fragments_bp) rec.fragments_bp += int64_t(x);
  }
  static void add_counters(FrameRecord& rec, const std::map<std::string, uint64_t>& c) {
    for (const auto& [k, v] : c) rec.counters[k] += v;
  }
  void account(FrameRecord& rec, const MapResult& r) {
    add_counters(rec, r.counters);
    rec.accel_cycles += r.accel_cycles;
    rec.energy_j += r.energy_j;
  }

  void densify(const DensifyParams& dp) {
    DensifyResult d;
    be.sm_kernel("densify_prune", [&] { d = densify_and_prune(map, adam, stats, dp, rng); }, map.size());
    apply_origin(d.origin);
  }

  // Forward-only render of the given keyframes: occlusion-aware visibility.
  void visibility_pass(const std::vector<int>& frames) {
    ++iteration_count;
    for (int f : frames) {
      Keyframe& kf = kfs.at(f);
      const auto rr = golden::render(map, with_pose(cam0, kf.T_cw), rs);
      kf.vis = visible_of(rr.fwd.n_touched);
    }
  }

  // ---------------------------------------------------------------------------- frame 0
  void initialize(const dataset::Frame& f, FrameRecord& rec) {
    Keyframe kf;
    kf.frame = 0;
    kf.T_cw = f.T_cw ? Mat4f(f.T_cw->cast<float>()) : Mat4f::Identity();
    kf.obs.color = f.rgb;
    kf.obs.depth = f.depth;
    poses.push_back(kf.T_cw);
    if (opt.initial_map) {
      // A given frame-0 map (e.g. cached): as if the initialisation had run.
      if (opt.initial_map->sh_degree != map.sh_degree || opt.initial_map->isotropic != map.isotropic)
        throw std::invalid_argument("initial map: SH degree / isotropy differ from gs.sh_degree / gs.isotropic");
      map = *opt.initial_map;
      adam = golden::GaussianAdam<float>(acfg);
      adam.append(map.size());
      stats.reset(map.size());
      active.assign(map.size(), 1);
      kfs[0] = std::move(kf);
      window = {0};
      kf_list = {0};
      iteration_count += cfg.slam.init_iters;
      rec.mapping_iterations = 0;
      visibility_pass({0});
      kf_ref = map.size();
      pruned_since_kf = 0;
      return;
    }
    insert_gaussians(kf, /*init=*/true);
    kfs[0] = std::move(kf);
    window = {0};
    kf_list = {0};

    const Keyframe& k0 = kfs.at(0);
    DensifyParams dp;
    dp.grad_threshold = kGradThreshold;
    dp.min_opacity = kInitMinOpacity;
    dp.extent = kCamerasExtent * kInitExtentFactor;
    dp.screen_size_prune = false;
    for (int it = 0; it < cfg.slam.init_iters; ++it) {
      ++iteration_count;
      MapRequest req;
      req.map = &map;
      req.adam = &adam;
      MapView v;
      v.cam = with_pose(cam0, k0.T_cw);
      v.obs = &k0.obs;
      req.views.push_back(v);
      req.loss = map_loss(false);
      req.isotropic_reg = false;
      req.iteration = iteration_count;
      req.update_lr = false;
      const MapResult r = be.map_iteration(req);
      account(rec, r);
      rec.loss = r.loss;
      stats.add(r.grad_norm_ndc, r.seen, r.max_radius);
      if (it % kInitDensifyEvery == 0) densify(dp);
      if (iteration_count == kInitOpacityReset) reset_opacity(map, adam, 0.01);
    }
    rec.mapping_iterations = cfg.slam.init_iters;
    visibility_pass({0});
    kf_ref = map.size();
    pruned_since_kf = 0;
  }

  // ---------------------------------------------------------------------------- mapping
  void map_keyframe(FrameRecord& rec) {
    const bool refine = cfg.slam.mapping_pose_refine;
    const int pw = cfg.slam.pose_window;
    const auto lrs = golden::pose_exposure_lrs(0.5 * cfg.slam.lr_trans, 0.5 * cfg.slam.lr_rot, cfg.slam.lr_exposure);
    for (int f : window)
      if (f != 0) kfs.at(f).adam = golden::VectorAdam<float>(lrs);
    std::vector<int> others;  // keyframes outside the window, creation order
    for (int f : kf_list)
      if (std::find(window.begin(), window.end(), f) == window.end()) others.push_back(f);

    DensifyParams dp;
    dp.grad_threshold = kGradThreshold;
    dp.min_opacity = kMapMinOpacity;
    dp.extent = kCamerasExtent;
    dp.screen_size_prune = true;
    dp.max_screen_size = kSizeThreshold;

    for (int it = 0; it < cfg.slam.mapping_iters; ++it) {
      ++iteration_count;
      std::vector<int> views = window;
      {
        std::vector<int> pool = others;
        const size_t take = std::min<size_t>(2, pool.size());
        for (size_t i = 0; i < take; ++i) {
          const size_t j = i + size_t(rng.below(pool.size() - i));
          std::swap(pool[i], pool[j]);
          views.push_back(pool[i]);
        }
      }
      MapRequest req;
      req.map = &map;
      req.adam = &adam;
      for (size_t p = 0; p < views.size(); ++p) {
        const Keyframe& kf = kfs.at(views[p]);
        MapView v;
        v.cam = with_pose(cam0, kf.T_cw);
        v.obs = &kf.obs;
        v.exp_a = kf.exp_a;
        v.exp_b = kf.exp_b;
        v.want_pose_grad = refine && p < window.size() && int(p) < pw && kf.frame != 0;
        req.views.push_back(v);
      }
      req.loss = map_loss(true);
      req.isotropic_reg = true;
      req.iteration = iteration_count;
      req.update_lr = true;
      const MapResult r = be.map_iteration(req);
      account(rec, r);
      stats.add(r.grad_norm_ndc, r.seen, r.max_radius);
      if (r.visibility.size() == views.size())
        for (size_t p = 0; p < window.size(); ++p) kfs.at(window[p]).vis = r.visibility[p];

      // Keyframe optimiser (poses of the newest pose_window keyframes, exposures of all).
      if (refine && r.pose_grad.size() == views.size() && r.exp_grad_a.size() == views.size()) {
        for (size_t p = 0; p < window.size(); ++p) {
          Keyframe& kf = kfs.at(window[p]);
          if (kf.frame == 0) continue;
          const bool pose = int(p) < pw;
          std::vector<float> params = {0, 0, 0, 0, 0, 0, kf.exp_a, kf.exp_b};
          std::vector<float> grads(8, 0.0f);
          for (int e = 0; e < 6; ++e) grads[size_t(e)] = r.pose_grad[p][e];
          grads[6] = r.exp_grad_a[p];
          grads[7] = r.exp_grad_b[p];
          std::vector<uint8_t> act(8, 1);
          if (!pose) std::fill(act.begin(), act.begin() + 6, uint8_t(0));
          kf.adam.step(params, grads, act);
          if (pose) {
            golden::Vec6<float> tau;
            for (int e = 0; e < 6; ++e) tau[e] = params[size_t(e)];
            kf.T_cw = golden::se3_exp(tau) * kf.T_cw;
          }
          kf.exp_a = params[6];
          kf.exp_b = params[7];
        }
      }

      const bool update = iteration_count % kUpdateEvery == kUpdateOffset;
      if (update) {
        densify(dp);
      } else if (iteration_count % kOpacityResetEvery == 0) {
        std::vector<uint8_t> vis(r.seen.size());
        for (size_t i = 0; i < vis.size(); ++i) vis[i] = r.seen[i] > 0 ? 1 : 0;
        reset_opacity_nonvisible(map, adam, vis, 0.4);
      }
    }
    rec.mapping_iterations = cfg.slam.mapping_iters;
    visibility_pass(window);
    for (int f : window) poses[size_t(f)] = kfs.at(f).T_cw;
  }

  // ---------------------------------------------------------------------------- frame k
  void process(const dataset::Frame& f, FrameRecord& rec) {
    const int k = int(f.index);
    const int last = window.front();
    const int j = k - last - 1;
    // keyframe_policy interval: the keyframes are known before tracking (full resolution, no
    // pruning, no re-track); covisibility: known only after tracking.
    const bool kf_known = kf_by_interval && k - last >= cfg.slam.kf_interval;
    int w = cam0.width, h = cam0.height;
    if (!kf_known) DownsampleSchedule::size_for(sched.divisor(j), cam0.width, cam0.height, w, h);
    const bool full = (w == cam0.width && h == cam0.height);
    Cam ct = cam0;
    golden::Observation<float> obs;
    double dilation_scale = 1.0;
    if (!full && ds_mode == DownsampleMode::subsample) {
      const int t = subsample_stride(sched.divisor(j));
      ct = subsample_camera(cam0, t);
      obs = subsample_observation(f.rgb, f.depth, t, cfg.slam.edge_threshold);
      dilation_scale = 1.0 / (double(t) * double(t));
      w = ct.width;
      h = ct.height;
    } else {
      if (!full) ct = render_camera_scaled(cam0, w, h);
      obs = make_observation(f.rgb, f.depth, w, h, cfg.slam.edge_threshold);
      if (!full && ds_mode == DownsampleMode::area) dilation_scale = (double(w) / cam0.width) * (double(h) / cam0.height);
    }
    rec.width = w;
    rec.height = h;

    std::vector<uint8_t> act = (scope_map || scope_frame) ? std::vector<uint8_t>(map.size(), 1) : active;
    act.resize(map.size(), 1);
    TrackRequest r;
    r.map = &map;
    r.cam = ct;
    r.obs = &obs;
    r.T_init = poses.back();
    r.max_iterations = cfg.slam.tracking_iters;
    r.convergence = cfg.slam.convergence;
    r.lr_trans = cfg.slam.lr_trans;
    r.lr_rot = cfg.slam.lr_rot;
    r.lr_exposure = cfg.slam.lr_exposure;
    r.loss = track_loss();
    r.pruning = pruning;
    if (kf_known) r.pruning.enabled = false;
    if (cap_from_keyframe) {
      const double c = std::clamp(pruning.cap, 0.0, 1.0);
      const uint64_t total = uint64_t(std::floor(c * double(kf_ref)));
      r.pruning.max_masked = total > pruned_since_kf ? total - pruned_since_kf : 0;
    }
    r.active = &act;
    r.frame_id = k;
    r.dilation_scale = dilation_scale;
    const TrackResult tr = be.track(r);
    rec.tracking_iterations = tr.iterations;
    rec.converged = tr.converged;
    rec.first_loss = tr.first_loss;
    rec.loss = tr.final_loss;
    rec.accel_cycles += tr.accel_cycles;
    add_counters(rec, tr.counters);
    rec.energy_j += tr.energy_j;
    for (uint64_t x : tr.intersections) rec.intersections += x;
    add_work(rec, tr);
    add_bp(rec, tr);

    const std::vector<uint8_t> vis = visible_of(tr.n_touched);
    const double md = median_depth(tr.depth, tr.opacity);
    const Keyframe& lk = kfs.at(last);
    // Covisibility within the tracking working set: Gaussians outside it (pruned on this or an
    // earlier frame, prune_scope tracking) cannot be visible now, so they are left out of the
    // last keyframe's set as well (with prune_scope map they are gone from the map anyway).
    std::vector<uint8_t> vis_last = lk.vis;
    if (!scope_map)
      for (size_t i = 0; i < vis_last.size() && i < act.size(); ++i) vis_last[i] = vis_last[i] && act[i];
    const bool create = kf_by_interval
                            ? kf_known
                            : keyframe_decision(kp, k, last, window.size(), to_d(tr.T_cw), to_d(lk.T_cw), md, vis,
                                                vis_last)
                                  .create;

    if (!create) {
      poses.push_back(tr.T_cw);
      if (tr.pruned > 0) {
        rec.pruned = tr.pruned;
        pruned_since_kf += tr.pruned;
        if (scope_map) {
          const std::vector<int64_t> origin = compact_map(map, adam, act);
          stats.grad_accum = remap(stats.grad_accum, origin, 0.0f);
          stats.denom = remap(stats.denom, origin, 0.0f);
          stats.max_radii = remap(stats.max_radii, origin, int32_t(0));
          apply_origin(origin);
        } else if (!scope_frame) {
          active = act;
        }
      }
      return;
    }

    // Keyframe: refine at full resolution without pruning when the first pass was reduced.
    Keyframe kf;
    kf.frame = k;
    kf.T_cw = tr.T_cw;
    kf.exp_a = tr.exp_a;
    kf.exp_b = tr.exp_b;
    std::vector<uint8_t> vis_k = vis;
    if (!full || tr.pruned > 0) {
      const golden::Observation<float> obs_full =
          make_observation(f.rgb, f.depth, cam0.width, cam0.height, cfg.slam.edge_threshold);
      TrackRequest r2 = r;
      r2.cam = cam0;
      r2.obs = &obs_full;
      r2.T_init = tr.T_cw;
      r2.exp_a = tr.exp_a;
      r2.exp_b = tr.exp_b;
      r2.pruning.enabled = false;
      r2.active = nullptr;
      r2.dilation_scale = 1.0;
      const TrackResult t2 = be.track(r2);
      rec.refine_iterations = t2.iterations;
      rec.loss = t2.final_loss;
      rec.converged = t2.converged;
      rec.accel_cycles += t2.accel_cycles;
      add_work(rec, t2);
      add_bp(rec, t2);
      add_counters(rec, t2.counters);
      rec.energy_j += t2.energy_j;
      kf.T_cw = t2.T_cw;
      kf.exp_a = t2.exp_a;
      kf.exp_b = t2.exp_b;
      vis_k = visible_of(t2.n_touched);
    }
    rec.keyframe = true;
    poses.push_back(kf.T_cw);

    std::vector<WindowEntry> entries;
    for (int id : window) entries.push_back({id, to_d(kfs.at(id).T_cw), &kfs.at(id).vis});
    const WindowUpdate wu = add_to_window(kp, {k, to_d(kf.T_cw), &vis_k}, entries);
    window = wu.window;
    kf_list.push_back(k);
    kf.obs.color = f.rgb;
    kf.obs.depth = f.depth;
    kf.vis = vis_k;
    insert_gaussians(kf, /*init=*/false);
    kfs[k] = std::move(kf);
    map_keyframe(rec);
    active.assign(map.size(), 1);
    kf_ref = map.size();
    pruned_since_kf = 0;
  }

  // ---------------------------------------------------------------------------- evaluation
  void evaluate(const dataset::Sequence& seq, SlamResult& res) {
    const size_t n = poses.size();
    if (n == 0) return;
    std::vector<Mat4d> est, gt, est_kf, gt_kf;
    bool all_gt = true;
    for (size_t k = 0; k < n; ++k) {
      const auto& info = seq.frame_info(k);
      if (!info.T_cw) {
        all_gt = false;
        break;
      }
      est.push_back(to_d(poses[k]));
      gt.push_back(*info.T_cw);
    }
    if (all_gt) {
      for (size_t id : res.keyframes) {
        est_kf.push_back(est[id]);
        gt_kf.push_back(gt[id]);
      }
      res.ate_all = dataset::ate_rmse(est, gt);
      res.ate_keyframes = dataset::ate_rmse(est_kf, gt_kf);
      res.has_ate = true;
    }
    // Rendering metrics (MonoGS eval_rendering: frames 0, n, 2n, ... < N-1, not keyframes; here a
    // keyframe on that grid is replaced by the frame after it, so a run whose keyframes fall on
    // the grid — keyframe_policy interval with kf_interval dividing n — is still evaluated).
    const size_t step = size_t(std::max(1, opt.eval_interval));
    double ps = 0, ss = 0;
    for (size_t g = 0; g + 1 < n; g += step) {
      size_t k = g;
      while (kfs.count(int(k)) && k + 1 < std::min(n - 1, g + step)) ++k;
      if (kfs.count(int(k)) || k + 1 >= n) continue;
      const dataset::Frame f = seq.load(k);
      auto rr = golden::render(map, with_pose(cam0, poses[k]), rs);
      golden::Image<float> img = std::move(rr.fwd.color);
      for (float& x : img.data) x = std::min(1.0f, std::max(0.0f, x));
      EvalImage e;
      e.frame = k;
      e.psnr = golden::psnr(img, f.rgb);
      e.ssim = golden::ssim(img, f.rgb);
      if (opt.keep_eval_images) e.render = std::move(img);
      ps += e.psnr;
      ss += e.ssim;
      res.eval.push_back(std::move(e));
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    res.psnr_mean = res.eval.empty() ? nan : ps / double(res.eval.size());
    res.ssim_mean = res.eval.empty() ? nan : ss / double(res.eval.size());
  }
};

Slam::Slam(const Config& cfg, Backend& backend, SlamOptions opt)
    : impl_(std::make_unique<Impl>(cfg, backend, std::move(opt))) {}
Slam::~Slam() = default;

const GaussianMap<float>& Slam::map() const { return impl_->map; }

SlamResult Slam::run(const dataset::Sequence& seq) {
  Impl& s = *impl_;
  if (s.ran) throw std::logic_error("Slam::run: a Slam runs one sequence");
  s.ran = true;
  const auto t0 = std::chrono::steady_clock::now();
  SlamResult res;
  s.cam0 = seq.intrinsics().camera<float>();
  const size_t N = seq.size();
  for (size_t k = 0; k < N; ++k) {
    if (s.opt.stop && s.opt.stop->load()) {
      res.stopped = true;
      break;
    }
    try {
      const dataset::Frame f = seq.load(k);
      FrameRecord rec;
      const uint64_t sm0 = s.be.sm_busy_ns();
      const double sme0 = s.be.sm_energy_j();
      rec.index = k;
      rec.timestamp = f.timestamp;
      rec.width = s.cam0.width;
      rec.height = s.cam0.height;
      if (k == 0) {
        rec.keyframe = true;
        s.initialize(f, rec);
      } else {
        s.process(f, rec);
      }
      // The SMs' share of the frame: every kernel (preprocessing, sorting, pruning, insertion,
      // densification; the edge-GPU reference also rendering and BP).
      rec.sm_ns = s.be.sm_busy_ns() - sm0;
      rec.sm_energy_j = s.be.sm_energy_j() - sme0;
      rec.energy_j += rec.sm_energy_j;
      rec.gaussians = s.map.size();
      rec.T_cw = to_d(s.poses.back());
      res.total_pruned += rec.pruned;
      res.frames.push_back(rec);
      if (s.opt.progress) {
        FrameProgress p;
        p.frame = k;
        p.total = N;
        p.record = &res.frames.back();
        s.opt.progress(p);
      }
    } catch (const std::exception& e) {
      // Stop at the failed frame; the result covers the frames completed before it.
      res.error = e.what();
      res.error_frame = k;
      res.bad_input = dynamic_cast<const dataset::DatasetError*>(&e) != nullptr;
      break;
    }
  }
  const size_t done = res.frames.size();
  if (s.poses.size() > done) s.poses.resize(done);  // a failed frame may have added its pose
  for (int id : s.kf_list)
    if (size_t(id) < done) res.keyframes.push_back(size_t(id));
  for (size_t k = 0; k < s.poses.size(); ++k) {
    res.trajectory.push_back({res.frames[k].timestamp, to_d(s.poses[k])});
    res.frames[k].T_cw = to_d(s.poses[k]);
  }
  res.gaussians = s.map.size();
  if (s.opt.evaluate && res.error.empty()) {
    s.evaluate(seq, res);
  } else if (s.opt.evaluate) {
    try {
      s.evaluate(seq, res);
    } catch (const std::exception&) {
      // The run already failed: its first error is the one reported; no metrics then.
      res.has_ate = false;
      res.eval.clear();
      res.psnr_mean = res.ssim_mean = std::numeric_limits<double>::quiet_NaN();
    }
  }
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace rtgs::slam

// The RTGS units compute what the golden model computes: a tracking frame run through the
// whole SoC (driver, SM firmware preprocessing/sorting each iteration, controller, REs, PEs,
// pose unit) gives bit-identical losses, images, 2D gradients and the same final pose as
// the golden tracking loop on the same inputs.
#include <catch2/catch.hpp>

#include <cstring>

#include "rtgs/driver/rtgs_driver.h"
#include "rtgs/firmware/protocol.hpp"
#include "rtgs/golden/tracking.hpp"
#include "rtgs/rtgs_regs.h"
#include "rtgs/soc/soc.hpp"
#include "scene_fixture.hpp"

using namespace rtgs;
using namespace sc_core;

namespace {
constexpr uint64_t kStore = 0x0100000, kBlock = 0x1000000, kObs = 0x2000000, kGrad = 0x3000000,
                   kPose = RTGS_DESC_BASE;

struct TrackRun {
  std::vector<double> losses;
  golden::Mat4<float> T;
  float a = 0, b = 0;
  uint32_t iterations = 0;
  int status = -99;
  std::string sm_error;
};

// Runs one non-keyframe tracking frame on the SoC.
TrackRun run_platform_frame(soc::Soc& soc, const golden::GaussianMap<float>& map, const golden::Camera<float>& cam,
                            const golden::Observation<float>& obs, const golden::Mat4<float>& T0, unsigned iters,
                            bool prune_scores = true) {
  TrackRun out;
  const auto store = firmware::serialize_store(map);
  soc.mem_write(kStore, store.data(), store.size());
  const auto ob = firmware::serialize_observation(obs);
  soc.mem_write(kObs, ob.data(), ob.size());
  firmware::PoseBlock pb;
  firmware::set_pose_matrix(pb, T0);
  soc.mem_write(kPose, &pb, sizeof pb);
  soc.host.app = [&](platform::HostCpu& h) {
    REQUIRE(rtgs_init(h.port(), 1000000000ull, 500) == 0);
    rtgs_frame_config fc{64u << 20, uint32_t(ob.size()), 16u << 20, iters, RTGS_REG_TECH_RESET,
                         0, 0, prune_scores ? 0u : 1u};
    rtgs_set_frame_config(&fc);
    auto p = firmware::SmFrameParams::make(soc.cfg, rtgs_next_seq(), 1, false);
    auto prev = std::make_shared<firmware::ProjectedBlock>();
    firmware::FrameKernels k;
    k.preprocess = [&, prev](platform::SmCluster& sm, unsigned) {
      firmware::PoseBlock cur;
      sm.bus.read(kPose, &cur, sizeof cur);
      auto c = cam;
      c.set_T_cw(firmware::pose_matrix(cur));
      golden::RasterSettings rs;
      firmware::kernel_preprocess(sm, kStore, c, rs, nullptr, /*resort=*/true, *prev, kBlock);
    };
    soc.sm.launch([&, p, k](platform::SmCluster& sm) {
      auto r = firmware::sm_run_frame(sm, p, k);
      out.sm_error = r.error;
    });
    REQUIRE(RTGS_execute(1, false, reinterpret_cast<void*>(kBlock), reinterpret_cast<void*>(kObs),
                         reinterpret_cast<void*>(kGrad), reinterpret_cast<void*>(kPose)) == 0);
    out.status = RTGS_check_status(1, true);
    h.bus.sync();
    while (!soc.sm.idle()) sc_core::wait(soc.sm.idle_event());
  };
  sc_start();
  firmware::PoseBlock done;
  soc.mem_read(kPose, &done, sizeof done);
  out.T = firmware::pose_matrix(done);
  out.a = done.exp_a;
  out.b = done.exp_b;
  out.iterations = done.iterations;
  for (const auto& rec : soc.accel.history()) out.losses.push_back(rec.loss);
  return out;
}
}  // namespace

namespace {
// One tracking frame on the units against the golden tracking loop; prune_scores: the PEs write
// pruning scores to the gradient buffer (FRAME_FLAGS bit 5 clear, the driver's track_flags 0).
void check_tracking_frame(bool prune_scores) {
  Config cfg;
  cfg.dram.size_mb = 128;
  cfg.sim.threads = 2;
  soc::Soc soc("soc", cfg);
  const auto map = rtgs_test::wall_scene(1200, 5);
  auto cam = rtgs_test::small_camera();
  golden::RasterSettings rs;
  cam.set_T_cw(golden::Mat4<float>::Identity());
  const auto ref = golden::render(map, cam, rs);
  const golden::Observation<float> obs{ref.fwd.color, ref.fwd.depth, {}};
  golden::Vec6<float> delta;
  delta << 0.01f, -0.008f, 0.005f, 0.004f, -0.003f, 0.002f;
  const golden::Mat4<float> T0 = golden::se3_exp(delta);

  constexpr uint32_t kUnwritten = 0xA5A5A5A5u;  // the gradient buffer before the frame
  const std::vector<uint32_t> fill(map.size(), kUnwritten);
  soc.mem_write(kGrad, fill.data(), fill.size() * 4);
  const auto run = run_platform_frame(soc, map, cam, obs, T0, 12, prune_scores);
  REQUIRE(run.status == RTGS_IDLE);
  CHECK(run.sm_error.empty());
  REQUIRE(run.iterations >= 1);

  // Golden: the same iterations.
  auto st = golden::TrackingState<float>::start(T0, cfg.slam.lr_trans, cfg.slam.lr_rot, cfg.slam.lr_exposure);
  golden::TrackingLossConfig lc;
  lc.alpha = cfg.slam.alpha;
  lc.rgb_boundary_threshold = cfg.slam.rgb_boundary_threshold;
  golden::TrackingIteration<float> last;
  std::vector<double> losses;
  for (uint32_t it = 0; it < run.iterations; ++it) {
    last = golden::tracking_iteration(map, cam, obs, st, rs, lc, cfg.slam.convergence, nullptr, nullptr,
                                      /*want_per_gaussian=*/true);
    losses.push_back(double(last.loss.loss));
  }
  CHECK(losses == run.losses);
  CHECK(st.T_cw == run.T);
  CHECK(st.exp_a == run.a);
  CHECK(st.exp_b == run.b);
  CHECK(last.fwd.color.data == soc.accel.last_forward().color.data);
  CHECK(last.fwd.depth.data == soc.accel.last_forward().depth.data);
  CHECK(last.grad2d.mean2d == soc.accel.last_grad2d().mean2d);
  CHECK(last.grad2d.conic == soc.accel.last_grad2d().conic);
  CHECK(last.grad2d.rgb == soc.accel.last_grad2d().rgb);
  CHECK(last.grads.pose == soc.accel.history().back().pose_grad);
  // And it tracked: the pose moved toward the truth.
  const float e0 = golden::se3_log<float>(T0).norm();
  const float e1 = golden::se3_log<float>(run.T).norm();
  CHECK(e1 < e0);
  // The PEs wrote pruning scores for every Gaussian when the frame asked for them, else none.
  std::vector<float> scores(map.size());
  soc.mem_read(kGrad, scores.data(), scores.size() * 4);
  size_t positive = 0, unwritten = 0;
  for (float v : scores) {
    uint32_t bits = 0;
    std::memcpy(&bits, &v, 4);
    positive += v > 0;
    unwritten += bits == kUnwritten;
  }
  if (prune_scores) {
    // The last iteration's scores, |dL/dmu| + lambda |dL/dSigma| of the golden Step 5.
    std::vector<float> expect(map.size());
    for (size_t i = 0; i < expect.size(); ++i)
      expect[i] = last.grads.mean3d_grad_norm[i] + float(cfg.algo.prune_lambda) * last.grads.cov3d_grad_norm[i];
    CHECK(scores == expect);
    CHECK(positive > map.size() / 4);
    CHECK(unwritten == 0);
  } else {
    CHECK(unwritten == map.size());
  }
}
}  // namespace

TEST_CASE("tracking on the units equals the golden tracking loop bit for bit", "[accelerator]") {
  check_tracking_frame(/*prune_scores=*/true);
}

TEST_CASE("tracking without pruning scores (FRAME_FLAGS bit 5 set) tracks the same and writes no scores",
          "[accelerator]") {
  check_tracking_frame(/*prune_scores=*/false);
}

#include "rtgs/timing/iteration_model.hpp"

TEST_CASE("on a real tracking workload every technique pays off and turning one off never speeds up", "[accelerator]") {
  Config cfg;
  cfg.dram.size_mb = 128;
  soc::Soc soc("soc", cfg);
  const auto map = rtgs_test::wall_scene(3000, 9);
  auto cam = rtgs_test::small_camera(128, 96);
  golden::RasterSettings rs;
  cam.set_T_cw(golden::Mat4<float>::Identity());
  const auto ref = golden::render(map, cam, rs);
  golden::Vec6<float> delta;
  delta << 0.01f, 0, 0, 0, 0.004f, 0;
  const auto run = run_platform_frame(soc, map, cam, {ref.fwd.color, ref.fwd.depth, {}}, golden::se3_exp(delta), 3);
  REQUIRE(run.status == RTGS_IDLE);
  REQUIRE(soc.accel.last_input() != nullptr);
  const auto& in = *soc.accel.last_input();
  const auto& stats = soc.accel.last_gradient_stats();
  REQUIRE(in.subtiles.size() == 8 * 6 * 16);
  REQUIRE(stats.size() == in.subtiles.size());

  auto total = [&](const Config& c) {
    const auto p = timing::TimingParams::from_config(c);
    timing::Wsu w(p.wsu);
    timing::time_iteration(p, in, stats, &w);  // previous iteration: records the WSU tables
    return timing::time_iteration(p, in, stats, &w);
  };
  const auto all_on = total(cfg);
  struct Sw { const char* name; bool Config::tech_section::*flag; };
  const Sw switches[] = {{"re_pe_pipelining", &Config::tech_section::re_pe_pipelining},
                         {"rb_reuse", &Config::tech_section::rb_reuse},
                         {"wsu_pairing", &Config::tech_section::wsu_pairing},
                         {"subtile_streaming", &Config::tech_section::subtile_streaming},
                         {"gmu", &Config::tech_section::gmu}};
  for (const auto& s : switches) {
    Config c = cfg;
    c.tech.*(s.flag) = false;
    const auto off = total(c);
    INFO(s.name << ": on " << all_on.total << " cycles, off " << off.total);
    CHECK(off.total >= all_on.total);
  }
  // The ones that act on this workload strictly.
  Config no_reuse = cfg;
  no_reuse.tech.rb_reuse = false;
  CHECK(total(no_reuse).re_end > all_on.re_end);
  Config no_wsu = cfg;
  no_wsu.tech.wsu_pairing = false;
  CHECK(total(no_wsu).busy_lane_cycles == all_on.busy_lane_cycles);
  CHECK(total(no_wsu).lane_idle_fraction > all_on.lane_idle_fraction);
  Config baseline = cfg;
  rtgs::config_apply_preset(baseline, "hw", "baseline");
  const auto base = total(baseline);
  INFO("baseline " << base.total << " vs rtgs " << all_on.total);
  CHECK(base.total > all_on.total);
}

TEST_CASE("a mapping iteration on the PEs updates the Gaussians exactly as the golden Adam step", "[accelerator]") {
  Config cfg;
  cfg.dram.size_mb = 128;
  soc::Soc soc("soc", cfg);
  const auto map = rtgs_test::wall_scene(800, 11);
  auto cam = rtgs_test::small_camera();
  golden::RasterSettings rs;
  cam.set_T_cw(golden::Mat4<float>::Identity());
  // Observation from a slightly different map: the mapping step has something to fix.
  auto target = map;
  for (auto& c : target.f_dc) c *= 0.8f;
  const auto ref = golden::render(target, cam, rs);
  const golden::Observation<float> obs{ref.fwd.color, ref.fwd.depth, {}};

  const auto store = firmware::serialize_store(map);
  soc.mem_write(kStore, store.data(), store.size());
  const auto ob = firmware::serialize_observation(obs);
  soc.mem_write(kObs, ob.data(), ob.size());
  firmware::PoseBlock pb;
  soc.mem_write(kPose, &pb, sizeof pb);
  const unsigned iters = 2;
  int status = -99;
  soc.host.app = [&](platform::HostCpu& h) {
    REQUIRE(rtgs_init(h.port(), 1000000000ull, 500) == 0);
    rtgs_frame_config fc{64u << 20, uint32_t(ob.size()), 16u << 20, iters, RTGS_REG_TECH_RESET, 0, 0, 0};
    rtgs_set_frame_config(&fc);
    auto p = firmware::SmFrameParams::make(soc.cfg, rtgs_next_seq(), 0, true);
    auto prev = std::make_shared<firmware::ProjectedBlock>();
    firmware::FrameKernels k;
    k.preprocess = [&, prev](platform::SmCluster& sm, unsigned) {
      firmware::kernel_preprocess(sm, kStore, cam, rs, nullptr, true, *prev, kBlock);
    };
    soc.sm.launch([p, k](platform::SmCluster& sm) { firmware::sm_run_frame(sm, p, k); });
    REQUIRE(RTGS_execute(0, true, reinterpret_cast<void*>(kBlock), reinterpret_cast<void*>(kObs),
                         reinterpret_cast<void*>(kGrad), reinterpret_cast<void*>(kPose)) == 0);
    status = RTGS_check_status(0, true);
    h.bus.sync();
    while (!soc.sm.idle()) sc_core::wait(soc.sm.idle_event());
  };
  sc_start();
  REQUIRE(status == RTGS_IDLE);
  golden::GaussianMap<float> after;
  {
    std::vector<uint8_t> img(store.size());
    soc.mem_read(kStore, img.data(), img.size());
    // parse the store image back (same layout as serialize_store)
    after = map;
    size_t off = 16;
    for (auto g : golden::kAllGroups) {
      auto& v = after.group(g);
      if (!v.empty()) std::memcpy(v.data(), img.data() + off, v.size() * 4);
      off += v.size() * 4;
    }
  }
  // Golden: the same mapping iterations (single view, exposure as in the pose block: 0).
  auto ref_map = map;
  golden::AdamConfig ac;
  golden::GaussianAdam<float> adam(ref_map, ac);
  golden::MappingLossConfig mc;
  mc.alpha = cfg.slam.alpha;
  mc.rgb_boundary_threshold = cfg.slam.rgb_boundary_threshold;
  for (unsigned it = 0; it < iters; ++it) {
    const auto r = golden::render(ref_map, cam, rs);
    const auto loss = golden::mapping_loss(r.fwd.color, r.fwd.depth, obs.color, obs.depth, 0.f, 0.f, mc);
    const auto g2 = golden::backward(r.proj, r.bins, r.fwd, cam, loss.d_color, loss.d_depth, rs);
    auto grads = golden::preprocess_backward(ref_map, cam, r.proj, g2, rs, true, false);
    golden::isotropic_loss(ref_map, grads.grads);  // MonoGS mapping adds L_iso
    adam.step(ref_map, grads.grads);
  }
  for (auto g : golden::kAllGroups) CHECK(after.group(g) == ref_map.group(g));
  CHECK(after.f_dc != map.f_dc);  // it really changed
}

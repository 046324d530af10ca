// A standalone driver program on the rtgs-vp SDK: builds a small scene, writes its Gaussian
// store into the modelled DRAM, and renders one frame on the RTGS units through the real
// protocol (the C driver's RTGS_execute / RTGS_check_status on the host CPU model, the built-in
// SM firmware for preprocessing and sorting). Reads the image and the statistics block back
// through shared memory (the C layouts of rtgs_blocks.h) and checks the image against the
// golden renderer. Usage: render_frame [out.ppm]. Exit 0: the frame matched.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include <rtgs/driver/rtgs_driver.h>  // the C99 driver
#include <rtgs/firmware/kernels.hpp>  // the SM firmware: preprocessing + sorting
#include <rtgs/firmware/protocol.hpp>
#include <rtgs/golden/rasterizer.hpp>  // the golden model, for the check
#include <rtgs/rtgs_blocks.h>          // shared-memory block layouts (C)
#include <rtgs/rtgs_regs.h>            // register map (C)
#include <rtgs/soc/soc.hpp>            // the SoC

namespace {

// A 5 x 5 grid of coloured Gaussians two metres in front of the camera.
rtgs::golden::GaussianMap<float> make_scene() {
  rtgs::golden::GaussianMap<float> m;
  m.resize(25);
  for (int i = 0; i < 25; ++i) {
    const float x = float(i % 5 - 2) * 0.25f, y = float(i / 5 - 2) * 0.2f;
    const float xyz[3] = {x, y, 2.0f + 0.05f * float(i % 3)};
    for (int k = 0; k < 3; ++k) m.xyz[i * 3 + k] = xyz[k];
    m.f_dc[i * 3 + 0] = 1.5f * float(i % 5) / 4.0f - 0.5f;
    m.f_dc[i * 3 + 1] = 1.5f * float(i / 5) / 4.0f - 0.5f;
    m.f_dc[i * 3 + 2] = 0.3f;
    m.opacity[i] = 2.0f;  // logit: alpha 0.88
    for (int k = 0; k < 3; ++k) m.scaling[i * 3 + k] = std::log(0.06f);
    m.rotation[i * 4] = 1.0f;
  }
  return m;
}

}  // namespace

int sc_main(int argc, char** argv) {
  rtgs::Config cfg;  // the paper's configuration (defaults); change fields as you need
  cfg.dram.size_mb = 128;
  rtgs::golden::Camera<float> cam;
  cam.width = 64; cam.height = 48;
  cam.fx = cam.fy = 60.0f; cam.cx = 31.5f; cam.cy = 23.5f;
  const auto scene = make_scene();

  // Elaborate the SoC: host CPU model, SMs, RTGS units, L2, LPDDR5. Once per process.
  rtgs::soc::Soc soc("soc", cfg);

  // DRAM layout of this program (anything outside the FLAGS/DESC carve-outs is the host's).
  const uint64_t kStore = 0x100000, kBlock = 0x400000, kImage = 0x1000000, kStats = 0x1100000;
  const uint64_t px = uint64_t(cam.width) * cam.height, kBlockCap = 8u << 20, kStatsBytes = 64u << 10;
  const auto store = rtgs::firmware::serialize_store(scene);
  soc.mem_write(kStore, store.data(), store.size());  // a loader's untimed write

  int status = -100;
  std::string sm_error;
  std::vector<float> image(px * 4);
  rtgs_stats_header stats{};
  rtgs_iteration_stats iter{};
  // The host application: runs on the host CPU model; every register and memory access below is
  // a timed transaction on the SoC's interconnect.
  soc.host.app = [&](rtgs::platform::HostCpu& h) {
    if (int rc = rtgs_init(h.port(), /*timeout_ns=*/20'000'000, /*poll_ns=*/500)) {
      std::fprintf(stderr, "rtgs_init: %s\n", rtgs_strerror(rc));
      return;
    }
    rtgs_frame_config fc{};
    fc.gaussians_bytes = uint32_t(kBlockCap);
    fc.gradient_bytes = uint32_t(px * 16);  // render only: colour (3 planes) + depth come back here
    fc.max_iterations = 1;
    fc.tech_mask = rtgs::firmware::tech_mask(cfg);
    fc.render_only = 1;
    rtgs_set_frame_config(&fc);
    rtgs_buffers b{kStats, uint32_t(kStatsBytes), 0, 0};
    rtgs_set_buffers(&b);

    // The SMs' side of the frame: preprocess + sort into the block, then Input_done.
    auto p = rtgs::firmware::SmFrameParams::make(cfg, rtgs_next_seq(), /*frame=*/0, /*keyframe=*/false);
    p.render_only = true;
    rtgs::golden::RasterSettings rs;
    auto prev = std::make_shared<rtgs::firmware::ProjectedBlock>();
    rtgs::firmware::FrameKernels k;
    k.preprocess = [&, prev, rs](rtgs::platform::SmCluster& sm, unsigned) {
      rtgs::firmware::kernel_preprocess(sm, kStore, cam, rs, nullptr, /*resort=*/true, *prev, kBlock);
    };
    soc.sm.launch([&, p, k](rtgs::platform::SmCluster& sm) { sm_error = rtgs::firmware::sm_run_frame(sm, p, k).error; });

    auto A = [](uint64_t a) { return reinterpret_cast<void*>(uintptr_t(a)); };
    int rc = RTGS_execute(0, false, A(kBlock), nullptr, A(kImage), A(RTGS_DESC_BASE));
    status = rc == 0 ? RTGS_check_status(0, /*blocking=*/true) : rc;
    h.bus.sync();
    while (!soc.sm.idle()) sc_core::wait(soc.sm.idle_event());
    if (status != RTGS_IDLE) return;
    h.port()->mem_read(h.port()->ctx, kImage, image.data(), image.size() * 4);
    h.port()->mem_read(h.port()->ctx, kStats, &stats, sizeof stats);
    h.port()->mem_read(h.port()->ctx, kStats + sizeof stats, &iter, sizeof iter);
  };
  sc_core::sc_start();

  if (status != RTGS_IDLE) {
    uint64_t addr = 0;
    const uint32_t code = rtgs_last_error(&addr);
    std::fprintf(stderr, "frame failed: %s (device error %u at 0x%llx)%s%s\n", rtgs_strerror(status), code,
                 (unsigned long long)addr, sm_error.empty() ? "" : "; SMs: ", sm_error.c_str());
    return 1;
  }
  if (stats.magic != RTGS_STATS_HEADER_MAGIC || stats.records != 1) {
    std::fprintf(stderr, "statistics block not written (magic 0x%08x, %u records)\n", stats.magic, stats.records);
    return 1;
  }
  // The golden model renders the same view; the units' image must match it.
  rtgs::golden::RasterSettings rs;
  const auto ref = rtgs::golden::render(scene, cam, rs);
  double max_err = 0, sum = 0;
  for (size_t i = 0; i < px * 3; ++i) {
    max_err = std::fmax(max_err, std::fabs(double(image[i]) - double(ref.fwd.color.data[i])));
    sum += image[i];
  }
  std::printf("frame 0 on the RTGS units: %llu cycles, %llu fragments blended, %.3g J, %.1f us simulated\n",
              (unsigned long long)iter.cycles, (unsigned long long)iter.fragments_blended, stats.energy_j,
              sc_core::sc_time_stamp().to_seconds() * 1e6);
  std::printf("image %dx%d: mean %.4f, max |units - golden| = %.3g\n", cam.width, cam.height, sum / double(px * 3), max_err);
  if (argc > 1) {  // binary PPM of the colour planes
    if (FILE* f = std::fopen(argv[1], "wb")) {
      std::fprintf(f, "P6\n%d %d\n255\n", cam.width, cam.height);
      for (size_t i = 0; i < px; ++i)
        for (int c = 0; c < 3; ++c) std::fputc(int(std::fmin(1.0f, std::fmax(0.0f, image[c * px + i])) * 255.0f + 0.5f), f);
      std::fclose(f);
    }
  }
  return max_err <= 1e-5 ? 0 : 1;
}

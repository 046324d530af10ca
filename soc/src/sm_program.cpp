#include "rtgs/soc/sm_program.hpp"

#include <fmt/format.h>

#include "rtgs/firmware/formats.hpp"
#include "rtgs/firmware/kernels.hpp"
#include "rtgs/firmware/protocol.hpp"

namespace rtgs::soc {

std::string check_sm_frame(const Soc& soc, const rtgs_sm_frame& f) {
  if (f.width == 0 || f.height == 0 || f.width > 8192 || f.height > 8192)
    return fmt::format("image size {}x{} outside [1, 8192]", f.width, f.height);
  if (!(f.fx > 0) || !(f.fy > 0)) return fmt::format("focal lengths {} / {} must be positive", f.fx, f.fy);
  if (!(f.dilation >= 0) || f.dilation > 100) return fmt::format("dilation {} outside [0, 100]", f.dilation);
  if (f.seq == 0) return "sequence number 0 (sequences start at 1: rtgs_next_seq())";
  if (f.block_bytes == 0) return "sorted-Gaussian block of 0 bytes";
  if (!soc.in_dram(f.store_addr, firmware::store_bytes(0, 0, false)))
    return fmt::format("Gaussian store at 0x{:x} outside DRAM", f.store_addr);
  if (!soc.in_dram(f.block_addr, f.block_bytes))
    return fmt::format("sorted-Gaussian block [0x{:x}, +{}) outside DRAM", f.block_addr, f.block_bytes);
  if (f.pose_addr && !soc.in_dram(f.pose_addr, sizeof(firmware::PoseBlock)))
    return fmt::format("pose block at 0x{:x} outside DRAM", f.pose_addr);
  return "";
}

namespace {

// One frame's SM side: the built-in Steps 1-2 for the frame's camera (or its pose block's).
struct FrameProgram {
  firmware::SmFrameParams p;
  rtgs_sm_frame f{};
  golden::Camera<float> cam;
  golden::RasterSettings rs;
  firmware::ProjectedBlock prev;

  void builtin_preprocess(platform::SmCluster& sm) {
    auto c = cam;
    if (f.pose_addr) {  // tracking: the pose the Pose Unit last wrote
      firmware::PoseBlock pb;
      sm.bus.read(f.pose_addr, &pb, sizeof pb);
      c.set_T_cw(firmware::pose_matrix(pb));
    }
    firmware::kernel_preprocess(sm, f.store_addr, c, rs, nullptr, /*resort=*/true, prev, f.block_addr);
    if (firmware::projected_bytes(prev) > f.block_bytes)
      throw std::runtime_error(fmt::format("sorted-Gaussian block of {} bytes exceeds its {} bytes",
                                           firmware::projected_bytes(prev), f.block_bytes));
  }
};

}  // namespace

void launch_sm_frame(Soc& soc, const rtgs_sm_frame& f, std::shared_ptr<std::string> error,
                     std::shared_ptr<const FirmwarePlugin> plugin) {
  auto prog = std::make_shared<FrameProgram>();
  prog->p = firmware::SmFrameParams::make(soc.cfg, f.seq, f.frame_id, f.keyframe != 0);
  prog->p.render_only = f.render_only != 0;
  prog->f = f;
  auto& cam = prog->cam;
  cam.width = int(f.width);
  cam.height = int(f.height);
  cam.fx = f.fx; cam.fy = f.fy; cam.cx = f.cx; cam.cy = f.cy;
  golden::Mat4<float> T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = f.T_cw[r * 4 + c];
  cam.set_T_cw(T);
  prog->rs.tile = soc.cfg.tile.size;
  prog->rs.subtile = soc.cfg.tile.subtile;
  if (f.dilation > 0) prog->rs.dilation = f.dilation;
  soc.sm.launch([prog, error, plugin](platform::SmCluster& sm) {
    const FirmwarePlugin* pl = plugin.get();
    try {
      if (!pl) {
        firmware::FrameKernels k;
        k.preprocess = [prog](platform::SmCluster& s, unsigned) { prog->builtin_preprocess(s); };
        *error = firmware::sm_run_frame(sm, prog->p, k).error;
        return;
      }
      firmware::PluginContext ctx(sm, *pl, &prog->p, [prog, &sm](uint32_t) { prog->builtin_preprocess(sm); });
      if (pl->abi().run_frame) {  // the plug-in's own frame loop
        const int rc = pl->abi().run_frame(ctx.api(), &prog->f);
        *error = rc == 0 ? "" : fmt::format("{}: run_frame returned {}", pl->describe(), rc);
      } else {
        firmware::FrameKernels k;
        k.preprocess = [prog, pl, &ctx](platform::SmCluster& s, unsigned it) {
          if (!pl->abi().preprocess) return prog->builtin_preprocess(s);
          if (const int rc = pl->abi().preprocess(ctx.api(), &prog->f, it); rc != 0)
            throw std::runtime_error(fmt::format("{}: preprocess returned {} in iteration {}", pl->describe(), rc, it));
        };
        if (pl->abi().prune)
          k.prune = [prog, pl, &ctx](platform::SmCluster&, unsigned it) {
            if (const int rc = pl->abi().prune(ctx.api(), &prog->f, it); rc != 0)
              throw std::runtime_error(fmt::format("{}: prune returned {} in iteration {}", pl->describe(), rc, it));
          };
        *error = firmware::sm_run_frame(sm, prog->p, k).error;
      }
    } catch (const std::exception& e) {  // a kernel failed: the device will miss a flag
      *error = fmt::format("SM kernel failed: {}", e.what());
    }
    if (pl) *error = firmware::blame_plugin(sm, prog->p, *pl, *error);
  });
}

}  // namespace rtgs::soc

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

void launch_sm_frame(Soc& soc, const rtgs_sm_frame& f, std::shared_ptr<std::string> error) {
  auto p = firmware::SmFrameParams::make(soc.cfg, f.seq, f.frame_id, f.keyframe != 0);
  p.render_only = f.render_only != 0;
  golden::Camera<float> cam;
  cam.width = int(f.width);
  cam.height = int(f.height);
  cam.fx = f.fx; cam.fy = f.fy; cam.cx = f.cx; cam.cy = f.cy;
  golden::Mat4<float> T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = f.T_cw[r * 4 + c];
  cam.set_T_cw(T);
  golden::RasterSettings rs;
  rs.tile = soc.cfg.tile.size;
  rs.subtile = soc.cfg.tile.subtile;
  auto prev = std::make_shared<firmware::ProjectedBlock>();
  firmware::FrameKernels k;
  k.preprocess = [f, cam, rs, prev](platform::SmCluster& sm, unsigned) mutable {
    if (f.pose_addr) {  // tracking: the pose the Pose Unit last wrote
      firmware::PoseBlock pb;
      sm.bus.read(f.pose_addr, &pb, sizeof pb);
      cam.set_T_cw(firmware::pose_matrix(pb));
    }
    firmware::kernel_preprocess(sm, f.store_addr, cam, rs, nullptr, /*resort=*/true, *prev, f.block_addr);
    if (firmware::projected_bytes(*prev) > f.block_bytes)
      throw std::runtime_error(fmt::format("sorted-Gaussian block of {} bytes exceeds its {} bytes",
                                           firmware::projected_bytes(*prev), f.block_bytes));
  };
  soc.sm.launch([p, k, error](platform::SmCluster& sm) {
    try {
      *error = firmware::sm_run_frame(sm, p, k).error;
    } catch (const std::exception& e) {  // a kernel failed: the device will miss a flag
      *error = fmt::format("SM kernel failed: {}", e.what());
    }
  });
}

}  // namespace rtgs::soc

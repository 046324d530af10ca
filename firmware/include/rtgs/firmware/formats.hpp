// Shared-memory data formats exchanged by the host, the SM firmware and the RTGS units
// (little-endian, float32): the observation block (image_data of RTGS_execute), the pose block
// (pose_buffer) and the score block the PEs write into the gradient buffer for pruning. The
// projected/sorted Gaussian block and the 3D Gaussian store are in kernels.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "rtgs/golden/tracking.hpp"
#include "rtgs/golden/types.hpp"
#include "rtgs/platform/bus_master.hpp"
#include "rtgs/rtgs_blocks.h"

namespace rtgs::firmware {

constexpr uint32_t kObsMagic = RTGS_OBSERVATION_HEADER_MAGIC;  // "RTOB"
constexpr uint32_t kPoseMagic = RTGS_POSE_BLOCK_MAGIC;          // "RTPS"

/// Observation: header {magic, w, h, flags (1: depth, 2: edge)} then colour (3 planes), depth
/// plane, edge plane (each w*h floats, present per flags).
std::vector<uint8_t> serialize_observation(const golden::Observation<float>& o);
/// Its size (validates the planes) and the image written into dst (that many bytes).
uint64_t observation_bytes(const golden::Observation<float>& o);
void serialize_observation_into(const golden::Observation<float>& o, uint8_t* dst);
golden::Observation<float> read_observation(platform::BusMaster& bus, uint64_t addr, uint32_t max_bytes);
/// The same into `o`, reusing its images' storage. functional: untimed (DMI / debug transport).
void read_observation_into(platform::BusMaster& bus, uint64_t addr, uint32_t max_bytes, golden::Observation<float>& o,
                           bool functional = false);
uint64_t observation_bytes(int w, int h, bool depth, bool edge);

/// Pose block (pose_buffer): the pose being tracked and what the Pose Unit reports back.
struct PoseBlock {
  uint32_t magic = kPoseMagic;
  uint32_t iterations = 0;  // tracking iterations done on this frame
  uint32_t converged = 0;
  uint32_t reserved = 0;
  float T_cw[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};  // row-major world->camera
  float exp_a = 0, exp_b = 0;  // exposure
  float tau[6] = {};           // tracking: last step applied (rho, theta)
  float loss = 0;              // loss of the last iteration
  // Mapping view (written by the accelerator after the view's pass): the view's pose gradient
  // dL/dtau (Merging Tree sum; zero unless FRAME_FLAGS bit 4) and exposure gradients dL/da, dL/db.
  float grad_tau[6] = {};
  float grad_a = 0, grad_b = 0;
  float pad[3] = {};
};
// Every field where blocks.yaml (rtgs_blocks.h) puts it: C and C++ agree by construction.
#define RTGS_CHECK_FIELD(f, off, bytes) \
  static_assert(offsetof(PoseBlock, f) == (off) && sizeof(PoseBlock::f) == (bytes), "PoseBlock::" #f " differs from blocks.yaml");
RTGS_POSE_BLOCK_FIELDS(RTGS_CHECK_FIELD)
#undef RTGS_CHECK_FIELD
static_assert(sizeof(PoseBlock) == RTGS_POSE_BLOCK_SIZE, "PoseBlock differs from blocks.yaml");

inline golden::Mat4<float> pose_matrix(const PoseBlock& p) {
  golden::Mat4<float> T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = p.T_cw[r * 4 + c];
  return T;
}
inline void set_pose_matrix(PoseBlock& p, const golden::Mat4<float>& T) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) p.T_cw[r * 4 + c] = T(r, c);
}

}  // namespace rtgs::firmware

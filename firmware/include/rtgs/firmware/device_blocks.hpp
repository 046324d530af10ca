// Shared-memory blocks between software and the RTGS units beyond the paper's four buffers
// (docs/protocol.md): the statistics block (STATS_ADDR) the units fill per iteration and at a
// frame's end, and the optimiser state block (OPT_ADDR) holding the Gaussians' Adam state that
// the PEs' mapping step reads and writes. Little-endian; offsets from the block start.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "rtgs/golden/adam.hpp"
#include "rtgs/golden/types.hpp"
#include "rtgs/rtgs_blocks.h"

namespace rtgs::firmware {

constexpr uint32_t kStatsMagic = RTGS_STATS_HEADER_MAGIC;   // "RTST"
constexpr uint32_t kOptMagic = RTGS_OPTIMIZER_HEADER_MAGIC;  // "RTOP"

/// Statistics block header (offset 0), written when the frame ends.
struct StatsHeader {
  uint32_t magic = kStatsMagic;
  uint32_t frame_id = 0, seq = 0;
  uint32_t records = 0;  ///< iteration records written (one per iteration run)
  uint32_t gaussians = 0, width = 0, height = 0;
  uint32_t outputs = 0;         ///< StatsOutput bits present after the records
  uint64_t outputs_offset = 0;  ///< where the outputs start
  double frame_loss = 0;        ///< mapping: the iteration's loss (views + isotropic term); tracking: the last iteration's
  double energy_j = 0;          ///< modelled energy of the frame (units, static, DRAM)
  uint64_t reserved = 0;
};
#define RTGS_CHECK_FIELD(f, off, bytes) \
  static_assert(offsetof(StatsHeader, f) == (off) && sizeof(StatsHeader::f) == (bytes), "StatsHeader::" #f " differs from blocks.yaml");
RTGS_STATS_HEADER_FIELDS(RTGS_CHECK_FIELD)
#undef RTGS_CHECK_FIELD
static_assert(sizeof(StatsHeader) == RTGS_STATS_HEADER_SIZE, "StatsHeader differs from blocks.yaml");

/// One record per iteration at kStatsRecordsOffset + i * sizeof(IterationStats), written as
/// the iteration's units finish.
struct IterationStats {
  uint32_t iteration = 0;
  uint32_t flags = 0;  ///< bit 0 keyframe, bit 1 render only
  uint64_t cycles = 0;  ///< the iteration on the units, from the WSUs' start to the Pose Unit's end
  uint64_t re_cycles = 0, gmu_cycles = 0, pe_cycles = 0, pose_cycles = 0, memory_stall_cycles = 0;
  uint64_t intersections = 0, fragments_visited = 0, fragments_blended = 0;
  double loss = 0;
  double energy_j = 0;
  uint64_t pixels = 0;             ///< pixels rendered
  uint64_t early_terminated = 0;   ///< of which stopped before their tile list's end
};
#define RTGS_CHECK_FIELD(f, off, bytes) \
  static_assert(offsetof(IterationStats, f) == (off) && sizeof(IterationStats::f) == (bytes), "IterationStats::" #f " differs from blocks.yaml");
RTGS_ITERATION_STATS_FIELDS(RTGS_CHECK_FIELD)
#undef RTGS_CHECK_FIELD
static_assert(sizeof(IterationStats) == RTGS_ITERATION_STATS_SIZE, "IterationStats differs from blocks.yaml");
constexpr uint64_t kStatsRecordsOffset = sizeof(StatsHeader);

/// Frame outputs after the records (each array 64-byte aligned, in bit order).
enum StatsOutput : uint32_t {
  kOutNTouched = 1u,    ///< u32 per Gaussian: pixels it contributed to in the last render
  kOutRadius = 2u,      ///< i32 per Gaussian: screen radius of the last projection (0: culled)
  kOutGrad2dNorm = 4u,  ///< f32 per Gaussian: |dL/dmean2D| in NDC of the last iteration
  kOutDepth = 8u,       ///< f32 per pixel: rendered depth of the last render
  kOutOpacity = 16u,    ///< f32 per pixel: accumulated opacity of the last render
};
/// What a frame writes: tracking the last render's n_touched, depth and opacity; a mapping view
/// its n_touched, radii and 2D-gradient norms (the host's densification statistics).
constexpr uint32_t kTrackingOutputs = kOutNTouched | kOutDepth | kOutOpacity;
constexpr uint32_t kMappingOutputs = kOutNTouched | kOutRadius | kOutGrad2dNorm;

struct StatsLayout {
  uint64_t outputs = 0;  ///< start of the outputs
  std::array<uint64_t, 5> offset{};  ///< per output bit (0 when absent)
  uint64_t bytes = 0;    ///< whole block
};
/// Layout of a block with `records` iteration records and `outputs` for n Gaussians, w x h pixels.
StatsLayout stats_layout(uint32_t records, uint32_t outputs, size_t n, int w, int h);

/// The frame's figures as software reads them back.
struct FrameStats {
  StatsHeader header;
  std::vector<IterationStats> records;
  std::vector<uint32_t> n_touched;
  std::vector<int32_t> radius;
  std::vector<float> grad2d_norm;
  std::vector<float> depth, opacity;
};
/// Parse a statistics block image of `bytes` bytes; throws std::runtime_error naming what is
/// wrong (bad magic, records or outputs beyond the block).
void parse_stats(const uint8_t* img, uint64_t bytes, FrameStats& out);

/// Optimiser state block header (offset 0); then the first moments (a Gaussian store image,
/// kernels.hpp) at kOptMomentsOffset, then the second moments right after them.
struct OptimizerHeader {
  uint32_t magic = kOptMagic;
  uint32_t version = 1;
  uint32_t gaussians = 0, sh_degree = 0, isotropic = 0;
  uint32_t initialized = 0;  ///< 0: no moments yet (created, zero, on the first step)
  uint32_t reserved[2] = {};
  int64_t steps[6] = {};     ///< per parameter group (golden::kAllGroups order)
  double lr[6] = {};
  double beta1 = 0.9, beta2 = 0.999, eps = 1e-15;
  uint8_t pad[104] = {};
};
#define RTGS_CHECK_FIELD(f, off, bytes) \
  static_assert(offsetof(OptimizerHeader, f) == (off) && sizeof(OptimizerHeader::f) == (bytes), "OptimizerHeader::" #f " differs from blocks.yaml");
RTGS_OPTIMIZER_HEADER_FIELDS(RTGS_CHECK_FIELD)
#undef RTGS_CHECK_FIELD
static_assert(sizeof(OptimizerHeader) == RTGS_OPTIMIZER_HEADER_SIZE, "OptimizerHeader differs from blocks.yaml");
constexpr uint64_t kOptMomentsOffset = sizeof(OptimizerHeader);

/// Bytes of the block for n Gaussians of that layout.
uint64_t optimizer_bytes(size_t n, int sh_degree, bool isotropic);
/// The image of `adam` (state for the n Gaussians of `params`' layout; uninitialised: zero
/// moments) into dst (optimizer_bytes(...) bytes).
void serialize_optimizer_into(const golden::GaussianAdam<float>& adam, const golden::GaussianMap<float>& params,
                              uint8_t* dst, int threads = 1);
/// Restore `adam` from an image of `bytes` bytes; the state must match `params`' count and
/// layout. Throws std::runtime_error naming the mismatch.
void parse_optimizer_into(const uint8_t* img, uint64_t bytes, const golden::GaussianMap<float>& params,
                          golden::GaussianAdam<float>& adam, int threads = 1);
/// Offsets of the moments' parameter arrays in the block (golden::kAllGroups order) and the
/// bytes one Gaussian takes in each: where the PEs' per-batch moment traffic goes.
struct OptimizerLayout {
  std::vector<uint64_t> m_arrays, v_arrays;
  std::vector<uint32_t> elem_bytes;
  uint64_t bytes = 0;
};
OptimizerLayout optimizer_layout(size_t n, int sh_degree, bool isotropic);

}  // namespace rtgs::firmware

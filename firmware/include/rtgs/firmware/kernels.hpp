// Firmware kernels of the SM stand-in (the paper's GPU-side Steps 1-2 and pruning): they
// read their inputs from the modelled memory through the SM's socket, compute with the
// golden library, write their outputs back, and charge the SM cost model (section `sm`).
//   - Gaussian store: the 3D map in DRAM (header + structure-of-arrays floats)
//   - preprocess: projection + tile intersection (Step 1), sorting (Step 2) when due
//   - prune: mask the lowest-scoring Gaussians from a score buffer
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "rtgs/golden/lookahead.hpp"
#include "rtgs/golden/rasterizer.hpp"
#include "rtgs/golden/types.hpp"
#include "rtgs/platform/bus_master.hpp"
#include "rtgs/platform/sm_cluster.hpp"
#include "rtgs/rtgs_blocks.h"

namespace rtgs::firmware {

constexpr uint32_t kStoreMagic = RTGS_STORE_HEADER_MAGIC;          // "RTSG": Gaussian store
constexpr uint32_t kProjectedMagic = RTGS_PROJECTED_HEADER_MAGIC;  // "RTPJ": projected + sorted block

/// Bytes the store of n Gaussians with this layout occupies (header + arrays).
uint64_t store_bytes(size_t n, int sh_degree, bool isotropic);
/// Functional (untimed) image of the store, e.g. for a loader writing it into DRAM.
std::vector<uint8_t> serialize_store(const golden::GaussianMap<float>& map);
/// serialize_store into dst (store_bytes(...) bytes), e.g. straight into shared memory;
/// `threads`: host threads for the copies (the bytes do not depend on it).
void serialize_store_into(const golden::GaussianMap<float>& map, uint8_t* dst, int threads = 1);
/// Functional (untimed) read of a store image into `m` (its buffers reused); throws
/// std::runtime_error on a bad header or a store of another Gaussian count / layout than
/// `expect_n` and m's SH degree / isotropy when expect_n is given (the host reading back the
/// store the PEs updated).
void parse_store_into(const uint8_t* img, golden::GaussianMap<float>& m, int64_t expect_n = -1, int threads = 1);
/// Timed load of the store at `addr` through `bus`; throws std::runtime_error on a bad header.
golden::GaussianMap<float> load_store(platform::BusMaster& bus, uint64_t addr);
/// The same into `m`, reusing its buffers (the units' per-iteration reads). `threads`: host
/// threads for the copies (the data and the transactions do not depend on it). functional:
/// untimed (DMI / debug transport), for a reader whose units carry the timing themselves.
void load_store_into(platform::BusMaster& bus, uint64_t addr, golden::GaussianMap<float>& m, int threads = 1,
                     bool functional = false);
/// Untimed write of the store image (the PEs' per-batch transactions carry the timing).
void write_store_functional(platform::BusMaster& bus, uint64_t addr, const golden::GaussianMap<float>& map,
                            int threads = 1);
/// Where each parameter group's array starts (offsets from the store start, golden::kAllGroups
/// order) and the bytes one Gaussian takes in it.
struct StoreLayout {
  std::vector<uint64_t> arrays;
  std::vector<uint32_t> elem_bytes;
  uint64_t bytes = 0;
};
StoreLayout store_layout(size_t n, int sh_degree, bool isotropic);
void write_store(platform::BusMaster& bus, uint64_t addr, const golden::GaussianMap<float>& map, int threads = 1);

/// The block the SMs hand to RTGS ("sorted Gaussians"): 2D attributes + sorted tile lists.
struct ProjectedBlock {
  golden::Projected<float> proj;
  golden::TileBins bins;
  golden::Camera<float> cam;  ///< intrinsics and the pose projected for
  uint64_t store_addr = 0;    ///< the 3D Gaussian store the block was projected from
  float dilation = 0.3f;      ///< low-pass dilation used (scaled for reduced-resolution tracking)
  /// The subtile-level intersection lists (re.fragment_rule subtile_list / footprint; empty
  /// with tile_list): built by the sorting step with the tile lists.
  golden::SubtileBins sub;
};
/// Block layout: header, one kProjRecordBytes 2D record per Gaussian (by id: mean2D, conic,
/// opacity, depth, colour, radius), the tile lists (u32 ids; tiles in order, each sorted by
/// depth), the per-tile [begin, end) ranges, then (when the block carries them) the subtile
/// lists' offsets (tiles x subtiles + 1 u32) and the subtile lists (u32 ids, tile by tile,
/// subtile by subtile, in depth order). Offsets from the block start.
constexpr uint32_t kProjRecordBytes = RTGS_PROJECTED_RECORD_SIZE;
struct ProjectedLayout {
  uint64_t records = 0, list = 0, ranges = 0, sub_ranges = 0, sub_list = 0, end = 0;
};
ProjectedLayout projected_layout(size_t n, size_t keys, size_t tiles = 0, size_t sub_ranges = 0, size_t sub_keys = 0);
uint64_t projected_bytes(const ProjectedBlock& b);
void write_projected(platform::BusMaster& bus, uint64_t addr, const ProjectedBlock& b, int threads = 1);
ProjectedBlock read_projected(platform::BusMaster& bus, uint64_t addr);
/// The same into `b`, reusing its buffers. functional: untimed (DMI or debug transport), for a
/// reader whose units carry the timing with their own record-granular transactions.
void read_projected_into(platform::BusMaster& bus, uint64_t addr, ProjectedBlock& b, int threads = 1,
                         bool functional = false);

struct PreprocessStats {
  size_t gaussians = 0, visible = 0, keys = 0;
  bool sorted = false;
  double preprocess_ns = 0, sort_ns = 0;
  uint64_t subtile_tests = 0, subtile_keys = 0;  ///< the subtile lists built (re.fragment_rule != tile_list)
  double subtile_ns = 0;
};

/// Steps 1-2 on the SMs: load the store at `store_addr`, project for `cam`, and when `resort`
/// (or no previous bins) rebuild and sort the tile lists; else keep `prev.bins` (the RTGS
/// algorithm reuses intersection and sorting between re-sorts). Writes the block at `out_addr`.
/// `on_projected` (optional) sees and may cull the projection before binning (pruning's mask).
/// `ahead` (optional): Steps 1-2 taken from it when it computed them for equal inputs (host
/// speed only: the same results, the same modelled time).
PreprocessStats kernel_preprocess(platform::SmCluster& sm, uint64_t store_addr, const golden::Camera<float>& cam,
                                  const golden::RasterSettings& rs, const uint8_t* active_mask, bool resort,
                                  ProjectedBlock& prev, uint64_t out_addr,
                                  const std::function<void(golden::Projected<float>&)>& on_projected = {},
                                  golden::Lookahead* ahead = nullptr);

/// Pruning on the SMs: read n float scores at `score_addr`, mask (set to 0 in `mask`) the
/// `count` lowest-scoring still-active Gaussians. Returns how many were newly masked.
size_t kernel_prune(platform::SmCluster& sm, uint64_t score_addr, size_t n, size_t count, std::vector<uint8_t>& mask);

}  // namespace rtgs::firmware

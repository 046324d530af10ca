// What flows between the RTGS units during one iteration (tokens: each written when its data
// exist, carrying no times and no pointers into another unit), and the iteration's read-only
// work description they share. The functional-first golden pass of the iteration (forward
// pass, then backward and Step 5 on the host threads) fills IterationWork before the units
// start; the units own the order, the hand-offs, the timing and the memory traffic
// (docs/units.md).
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include <systemc>

#include "rtgs/common/snapshot.hpp"
#include "rtgs/platform/tlm_ext.hpp"
#include "rtgs/timing/params.hpp"

namespace rtgs::modules {

/// One subtile's per-pixel workload (from the functional forward pass).
struct SubtileWorkload {
  uint32_t id = 0;             ///< global subtile id (WSU table key)
  uint32_t tile = 0;           ///< tile id (a tile's subtiles are consecutive)
  uint32_t index_in_tile = 0;  ///< row-major index inside the tile
  timing::SubtileWork work;
};

/// WSU -> RE: one subtile to render and back-propagate, with the lane pairing to use (the
/// WSU's table, moved into the job; the RE hands the storage back with SubtileDone).
struct SubtileJob {
  uint32_t subtile = 0;  ///< index into IterationWork::subtiles
  timing::Pairing pairs;
  bool end = false;  ///< no more subtiles this iteration
};

/// RE -> WSU: the subtile is done (its per-pixel completion order goes into the next
/// iteration's table).
struct SubtileDone {
  uint32_t subtile = 0;
  timing::Pairing pairs;  ///< the job's pairing storage, back for reuse
};

/// RE -> GMU: a subtile's 2D gradients, all emitted (written at the end of its BP). With
/// tech.gmu off they went to the L2 atomics already and the GMU only passes the subtile on.
struct GradPacket {
  uint32_t subtile = 0;
  bool atomic = false;
  bool end = false;
};

/// GMU -> Stage Buffer: a subtile's merged gradients (unique Gaussians), out of the GMU's tree.
struct MergedPacket {
  uint32_t subtile = 0;
  bool end = false;
};

/// Stage Buffer -> PE: up to pe.lanes complete Gaussians (their Gaussian-level 2D gradients).
struct PeBatch {
  std::vector<uint32_t> ids;
  bool end = false;
};

/// PE -> Merging Tree: the per-Gaussian pose gradients of one batch.
struct PosePartial {
  uint32_t pe = 0;
  uint32_t gaussians = 0;
  bool end = false;
};

/// Merging Tree -> Pose Unit: the summed pose gradient of the iteration.
struct PoseTotal {
  uint64_t partials = 0;
};

/// Where a subtile's data lives and how much of it the RE walks.
struct SubtileGeom {
  uint32_t tile_index = 0;    ///< position of its tile in the processing order (Stage Buffer input)
  uint32_t stream = 0;        ///< its fetch stream (IterationWork::tile_pieces): its tile's, or its own subtile list's
  uint32_t list_begin = 0;    ///< first entry of its tile list in the block's list array
  uint32_t list_end = 0;      ///< one past its tile list's last entry
  uint32_t fetch_entries = 0; ///< entries of its stream the forward pass walks (until its last pixel terminates)
  uint32_t bp_entries = 0;    ///< entries the BP walks without R&B reuse
  uint64_t footprint_tests = 0;  ///< re.fragment_rule footprint: (pixel, entry) footprint tests
  uint32_t rb_values = 0;     ///< R&B values written in forward / read in BP (sum blended)
  uint16_t x0 = 0, y0 = 0;    ///< its first pixel
  uint8_t w = 0, h = 0;       ///< pixels inside the image
};

/// Shared-memory layout the units address (absolute bus addresses).
struct UnitAddresses {
  // sorted_gaussians block: tile lists (u32 ids) and 2D records (record_bytes each, by id)
  uint64_t list = 0, records = 0;
  uint32_t record_bytes = 48;
  uint32_t line_bytes = 64;  ///< Gaussian Sharing Cache line (the REs read tile lists in whole lines)
  // observation planes (w*h floats each): colour 0..2, depth, edge
  uint64_t obs_planes[5] = {};
  int obs_planes_n = 0;
  uint32_t width = 0, height = 0;  ///< image size (planes)
  // gradient buffer: scores (4 B per Gaussian), 2D gradient records (atomics, stage spills),
  // per-RE R&B rings; render-only frames: colour (3 planes) + depth at grad
  uint64_t grad = 0, scores = 0, grad_records = 0, rb_rings = 0;
  uint32_t grad_record_bytes = 40, rb_ring_bytes = 16384, rb_value_bytes = 12;
  // 3D Gaussian store: one array per parameter group, element_bytes[g] per Gaussian
  std::vector<uint64_t> store_arrays;
  std::vector<uint32_t> store_elem_bytes;
  // optimiser state block (mapping step, OPT_ADDR): first and second moments, the store's
  // per-group element sizes; empty without a block
  std::vector<uint64_t> opt_m_arrays, opt_v_arrays;
  uint64_t pose = 0;
};

/// The loss units' observation reads, per subtile (its rows of every plane): the same pieces
/// while the image layout and the planes stay, so they are built once per layout, not per
/// iteration. Offsets from the first plane.
struct ObsGathers {
  std::vector<platform::GatherPiece> pieces;
  std::vector<uint32_t> begin;               ///< per subtile, + 1: its pieces [begin[k], begin[k + 1])
  std::vector<platform::GatherSummary> sum;  ///< per subtile
};
/// Those reads' walks through the Gaussian Sharing Cache's sampled sets for one observation
/// address (a view): per subtile its lines [begin[k], begin[k + 1]) and counts.
struct ObsWalks {
  uint64_t base = 0;
  std::vector<uint64_t> lines;
  std::vector<uint32_t> begin, all, rep;
  platform::SampledWalk walk(size_t k, const platform::LineSampling& s) const {
    platform::SampledWalk w;
    w.lines = lines.data() + begin[k];
    w.n = begin[k + 1] - begin[k];
    w.all_lines = all[k];
    w.repeats = rep[k];
    w.base = base;
    w.sampling = s;
    return w;
  }
};

/// The iteration as the units see it (written by the accelerator before the units start,
/// read-only while they run).
struct IterationWork {
  bool mapping = false, render_only = false;
  bool pose_needed = false;   ///< tracking, or a mapping view returning its pose gradient
  bool scores = false;        ///< tracking frame that prunes: the PEs write pruning scores
  bool adam_step = false;     ///< mapping view that ends the mapping iteration: Adam + store write-back
  uint64_t generation = 0;    ///< iterations started (names the iteration's memoised fetch streams)
  bool shared_streams = false;  ///< a stream is its tile's, walked by each of its subtiles (re.fragment_rule tile_list)
  const timing::TimingParams* params = nullptr;
  const std::vector<SubtileWorkload>* subtiles = nullptr;     ///< dispatch order
  const std::vector<timing::GradientStats>* grads = nullptr;  ///< per subtile
  /// Per tile (processing order): the sorted unique Gaussian ids of its merged gradients.
  const std::vector<std::vector<uint32_t>>* tile_gaussians = nullptr;
  std::vector<SubtileGeom> geom;                    ///< per subtile
  std::vector<uint32_t> tile_subtiles;              ///< per tile (processing order): subtile count
  const uint32_t* list = nullptr;                   ///< the tile lists (entry -> Gaussian id)
  /// Per stream (a tile's list with re.fragment_rule tile_list, else a subtile's list): the REs'
  /// fetch stream (pieces from addr.records: the list's lines and the 2D records, entry by
  /// entry) and, per entry e, the number of pieces of entries [0, e].
  const std::vector<std::vector<platform::GatherPiece>>* tile_pieces = nullptr;
  const std::vector<std::vector<uint32_t>>* tile_piece_end = nullptr;
  /// Optional, per tile and entry e: the summary of the pieces of entries [0, e] (else the
  /// REs' bus summarises each gather's pieces itself).
  const std::vector<std::vector<platform::GatherSummary>>* tile_piece_sum = nullptr;
  /// The observation reads per subtile and their walks through the Gaussian Sharing Cache's
  /// sampled sets (`gsc_sampling`), set when addr.obs_planes_n > 0.
  platform::LineSampling gsc_sampling;
  const ObsGathers* obs = nullptr;
  const ObsWalks* obs_walk = nullptr;
  uint32_t gaussians = 0;
  UnitAddresses addr;
  const SubtileWorkload& subtile(uint32_t k) const { return (*subtiles)[k]; }
};

/// A tile's fetch stream for the REs: entry by entry (the first `need` entries of its list,
/// ids[0..]), the tile-list line holding the entry when it starts one (whole lines up to the
/// list's end at list_end, so a shorter walk's pieces are a prefix of a longer one's), then the
/// entry's 2D record. Offsets from `base` (the records array); piece_end[e] = pieces of
/// entries [0, e], and (if given) prefix[e] their summary.
inline void build_fetch_stream(const uint32_t* ids, uint32_t need, uint64_t list_addr, uint64_t list_end, uint64_t base,
                               uint64_t line, uint32_t record_bytes, std::vector<platform::GatherPiece>& pieces,
                               std::vector<uint32_t>& piece_end,
                               std::vector<platform::GatherSummary>* prefix = nullptr) {
  // Written by index into storage sized for the worst case (a list line and a record per
  // entry), then trimmed: no capacity test per element (the vectors are reused per iteration).
  pieces.resize(2 * size_t(need));
  piece_end.resize(need);
  if (prefix != nullptr) prefix->resize(need);
  platform::GatherPiece* out = pieces.data();
  size_t n = 0;
  uint64_t bytes = 0, extent = 0;
  bool empty = record_bytes == 0;
  for (uint32_t e = 0; e < need; ++e) {
    const uint64_t a = list_addr + 4 * uint64_t(e);
    if (e == 0 || a % line == 0) {
      const auto len = uint32_t(std::min(list_end, (a / line + 1) * line) - a);
      out[n++] = {a - base, len};
      empty |= len == 0;
      bytes += len;
      extent = std::max(extent, a - base + len);
    }
    const uint64_t r = uint64_t(ids[e]) * record_bytes;
    out[n++] = {r, record_bytes};
    bytes += record_bytes;
    extent = std::max(extent, r + record_bytes);
    piece_end[e] = uint32_t(n);
    if (prefix != nullptr) (*prefix)[e] = platform::GatherSummary{bytes, extent, empty};
  }
  pieces.resize(n);
}

/// The accelerator clock: cycles <-> simulated time.
struct Clock {
  sc_core::sc_time cycle = sc_core::sc_time(2, sc_core::SC_NS);
  sc_core::sc_time cycles(int64_t n) const { return sc_core::sc_time::from_value(cycle.value() * uint64_t(n < 0 ? 0 : n)); }
  /// Cycles (rounded to nearest) of a duration.
  int64_t to_cycles(const sc_core::sc_time& t) const {
    return int64_t((t.value() + cycle.value() / 2) / cycle.value());
  }
  double to_cycles_exact(uint64_t ps) const { return double(ps) / double(cycle.value()); }
};

/// Where each unit finds the iteration in flight: set by the accelerator before it opens the
/// iteration, read-only for the units (no unit writes through it).
struct IterationBoard {
  const IterationWork* work = nullptr;
  IterationSnapshot* snapshot = nullptr;  ///< VP instrumentation: the REs log their subtiles here (report)
  sc_core::sc_time start;                 ///< when the iteration opened
};

}  // namespace rtgs::modules

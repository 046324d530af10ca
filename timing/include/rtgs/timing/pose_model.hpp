// Merging Tree + Pose Computing Unit (tracking only): after the last PE batch the per-Gaussian
// pose gradients of all pe.count x pe.lanes lanes are summed by a binary merging tree of
// ceil(log2(pe.count * pe.lanes)) = 8 levels of pose.tree_adder_cycles (1), then the pose
// unit runs pose.update_cycles (40: Adam on tau, Exp map, convergence test). Mapping: 0, or the
// tree alone for a view whose pose gradient is returned (keyframe pose refinement; the host
// steps the keyframe poses).
#pragma once

#include "rtgs/timing/types.hpp"

namespace rtgs {
struct Config;
}

namespace rtgs::timing {

struct PoseParams {
  int pe_count = 16;
  int pe_lanes = 16;
  int tree_adder_cycles = 1;
  int update_cycles = 40;
  static PoseParams from_config(const Config& cfg);
  int tree_levels() const { return ceil_log2(static_cast<std::int64_t>(pe_count) * pe_lanes); }
  Cycles tree_cycles() const { return Cycles{tree_levels()} * tree_adder_cycles; }
};

/// Cycles from the last PE batch to the updated pose: tree + update (tracking); in mapping
/// the tree when the view's pose gradient is summed, else 0.
Cycles pose_cycles(const PoseParams& p, bool mapping = false, bool pose_gradient = false);

}  // namespace rtgs::timing

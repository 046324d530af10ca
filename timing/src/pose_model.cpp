// Merging tree + pose unit timing (see pose_model.hpp).
#include "rtgs/timing/pose_model.hpp"

#include "rtgs/common/config.hpp"

namespace rtgs::timing {

PoseParams PoseParams::from_config(const Config& cfg) {
  PoseParams p;
  p.pe_count = cfg.pe.count;
  p.pe_lanes = cfg.pe.lanes;
  p.tree_adder_cycles = cfg.pose.tree_adder_cycles;
  p.update_cycles = cfg.pose.update_cycles;
  return p;
}

Cycles pose_cycles(const PoseParams& p, bool mapping, bool pose_gradient) {
  if (mapping) return pose_gradient ? p.tree_cycles() : 0;
  return p.tree_cycles() + p.update_cycles;
}

}  // namespace rtgs::timing

// The RTGS units, one module per folder under modules/ (umbrella header).
#pragma once

#include <cstdint>

#include "rtgs/modules/fifo.hpp"
#include "rtgs/modules/gmu.hpp"
#include "rtgs/modules/merging_tree.hpp"
#include "rtgs/modules/pose_unit.hpp"
#include "rtgs/modules/preprocessing_engine.hpp"
#include "rtgs/modules/rendering_engine.hpp"
#include "rtgs/modules/stage_buffer.hpp"
#include "rtgs/modules/work.hpp"
#include "rtgs/modules/wsu.hpp"

namespace rtgs::modules {

/// Cycles of one iteration, per unit and in total (accelerator clock), as the units ran it.
struct UnitCycles {
  uint64_t re = 0;      ///< last RE done (rendering + rendering BP, incl. merge stalls)
  uint64_t gmu = 0;     ///< gradient-merging busy cycles (max over GMUs)
  uint64_t pe = 0;      ///< last PE batch done (from iteration start)
  uint64_t pose = 0;    ///< merging tree + pose unit after the last PE batch
  uint64_t memory = 0;  ///< largest memory stall of one unit (cycles its phases waited for data)
  uint64_t total = 0;   ///< iteration start to the Pose Unit's end
};

}  // namespace rtgs::modules

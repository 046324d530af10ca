// The RTGS units, one module per folder under modules/ (umbrella header).
#pragma once

#include <cstdint>

#include "rtgs/modules/gmu.hpp"
#include "rtgs/modules/pose_unit.hpp"
#include "rtgs/modules/preprocessing_engine.hpp"
#include "rtgs/modules/rendering_engine.hpp"
#include "rtgs/modules/stage_buffer.hpp"
#include "rtgs/modules/wsu.hpp"

namespace rtgs::modules {

/// Cycles of one iteration, per unit and in total (accelerator clock).
struct UnitCycles {
  uint64_t re = 0;      ///< rendering + rendering BP makespan over the REs (incl. merge stalls)
  uint64_t gmu = 0;     ///< gradient-merging busy cycles (max over GMUs, or the atomic resource)
  uint64_t pe = 0;      ///< preprocessing-BP end (from iteration start)
  uint64_t pose = 0;    ///< merging tree + pose unit
  uint64_t memory = 0;  ///< memory-bound time of the iteration's traffic
  uint64_t total = 0;
};

}  // namespace rtgs::modules

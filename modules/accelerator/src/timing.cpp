// Timing of one accelerator iteration from the units' cycle models (rtgs_timing).
#include "rtgs/modules/accelerator.hpp"

namespace rtgs::modules {

UnitCycles Accelerator::iteration_timing(const FrameDescriptor&) {
  UnitCycles c;  // filled from the rtgs_timing models (next step)
  return c;
}

}  // namespace rtgs::modules

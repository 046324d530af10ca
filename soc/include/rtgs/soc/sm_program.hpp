// The built-in SM firmware's frame program for a frame described by an rtgs_sm_frame (the
// SM_RUN_FRAME message of `rtgs-vp serve`, or an in-process program): per iteration project and
// sort the Gaussian store for the frame's camera into the sorted-Gaussian block (Steps 1-2),
// then the flag handshake of firmware::sm_run_frame.
#pragma once

#include <memory>
#include <string>

#include "rtgs/driver/rtgs_wire.h"
#include "rtgs/soc/soc.hpp"

namespace rtgs::soc {

/// What is wrong with `f` for this SoC ("" when it can run): sizes, addresses outside DRAM.
std::string check_sm_frame(const Soc& soc, const rtgs_sm_frame& f);

/// Queue the frame program on the SMs. `error` (shared with the caller) receives the SMs'
/// error text, "" when the frame went through.
void launch_sm_frame(Soc& soc, const rtgs_sm_frame& f, std::shared_ptr<std::string> error);

}  // namespace rtgs::soc

// The SM firmware's frame program for a frame described by an rtgs_sm_frame (the SM_RUN_FRAME
// message of `rtgs-vp serve`, or an in-process program): per iteration project and sort the
// Gaussian store for the frame's camera into the sorted-Gaussian block (Steps 1-2), then the
// flag handshake of firmware::sm_run_frame; or a firmware plug-in's kernels (rtgs_firmware.h).
#pragma once

#include <memory>
#include <string>

#include "rtgs/driver/rtgs_wire.h"
#include "rtgs/firmware/plugin.hpp"
#include "rtgs/soc/soc.hpp"

namespace rtgs::soc {

using firmware::FirmwarePlugin;

/// What is wrong with `f` for this SoC ("" when it can run): sizes, addresses outside DRAM.
std::string check_sm_frame(const Soc& soc, const rtgs_sm_frame& f);

/// Queue the frame program on the SMs: the built-in firmware, or `plugin`'s kernels. `error`
/// (shared with the caller) receives the SMs' error text, "" when the frame went through.
void launch_sm_frame(Soc& soc, const rtgs_sm_frame& f, std::shared_ptr<std::string> error,
                     std::shared_ptr<const FirmwarePlugin> plugin = nullptr);

}  // namespace rtgs::soc

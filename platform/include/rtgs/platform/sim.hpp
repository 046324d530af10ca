// Simulation bootstrap shared by the rtgs-vp binary and the tests: routes SystemC reports
// into the spdlog sink, shows simulated time in every log line, sets the TLM quantum.
#pragma once

#include <string>

#include "rtgs/common/config.hpp"

namespace rtgs::platform {

/// Install the report handler and log time source; set the global quantum from cfg.
void sim_setup(const Config& cfg);
/// Simulated time as text for log lines, e.g. "12.345 us".
std::string sim_time_text();
/// "SystemC 3.0.1-Accellera" style version of the SystemC library linked in.
std::string systemc_version();

}  // namespace rtgs::platform

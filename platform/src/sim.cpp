#include "rtgs/platform/sim.hpp"

#include <cstdio>

#include <fmt/format.h>
#include <systemc>
#include <tlm>
#include <tlm_utils/tlm_quantumkeeper.h>

#include "rtgs/common/log.hpp"

namespace rtgs::platform {
namespace {

void report_handler(const sc_core::sc_report& rep, const sc_core::sc_actions& actions) {
  using namespace sc_core;
  if (actions & (SC_DISPLAY | SC_LOG)) {
    auto lg = rtgs::log::get("systemc");
    std::string msg = rep.get_msg_type();
    if (rep.get_msg() && *rep.get_msg()) msg += std::string(": ") + rep.get_msg();
    if (rep.get_process_name() && *rep.get_process_name())
      msg += fmt::format(" (process {})", rep.get_process_name());
    switch (rep.get_severity()) {
      case SC_INFO: lg->info("{}", msg); break;
      case SC_WARNING: lg->warn("{}", msg); break;
      case SC_ERROR:
      case SC_FATAL: lg->error("{}", msg); break;
      default: lg->info("{}", msg); break;
    }
  }
  sc_report_handler::default_handler(rep, actions & ~(SC_DISPLAY | SC_LOG));
}

}  // namespace

std::string sim_time_text() {
  const double ns = sc_core::sc_time_stamp().to_seconds() * 1e9;
  if (ns < 1e3) return fmt::format("{:.1f} ns", ns);
  if (ns < 1e6) return fmt::format("{:.3f} us", ns / 1e3);
  if (ns < 1e9) return fmt::format("{:.3f} ms", ns / 1e6);
  return fmt::format("{:.6f} s", ns / 1e9);
}

std::string systemc_version() {
  return fmt::format("SystemC {}", sc_core::sc_release());
}

void sim_setup(const Config& cfg) {
  sc_core::sc_report_handler::set_handler(&report_handler);
  rtgs::log::set_time_source(&sim_time_text);
  tlm_utils::tlm_quantumkeeper::set_global_quantum(sc_core::sc_time(cfg.sim.quantum_ns, sc_core::SC_NS));
}

}  // namespace rtgs::platform

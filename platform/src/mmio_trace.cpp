// Register and flag-buffer access trace (see mmio_trace.hpp).
#include "rtgs/platform/mmio_trace.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "rtgs/platform/tlm_ext.hpp"

namespace rtgs::platform {

MmioTrace::MmioTrace(const std::string& path) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw std::runtime_error(fmt::format("cannot write the mmio trace {}: {}", path, std::strerror(errno)));
  std::fputs("# rtgs-vp register trace: time_ns initiator op target value [after | words]\n", f_);
}

MmioTrace::~MmioTrace() {
  if (f_) std::fclose(f_);
}

void MmioTrace::line(const sc_core::sc_time& t, const char* who, const std::string& rest) {
  std::fprintf(f_, "%14.3f %-5s %s\n", t.to_seconds() * 1e9, who, rest.c_str());
}

void MmioTrace::reg(const sc_core::sc_time& t, int initiator, bool write, const std::string& name, uint32_t value,
                    uint32_t after) {
  if (write)
    line(t, initiator_name(initiator), fmt::format("W {:<16} 0x{:08x} -> 0x{:08x}", name, value, after));
  else
    line(t, initiator_name(initiator), fmt::format("R {:<16} 0x{:08x}", name, value));
}

void MmioTrace::note(const sc_core::sc_time& t, const char* who, const std::string& text) {
  line(t, who, "= " + text);
}

void MmioTrace::flag(const sc_core::sc_time& t, int initiator, const char* flag, unsigned first_word,
                     const uint32_t* words, unsigned n) {
  static const char* const kWord[4] = {"seq", "frame", "iter", "value"};
  std::string w;
  for (unsigned i = 0; i < n && first_word + i < 4; ++i)
    w += fmt::format("{}{}={}", i ? " " : "", kWord[first_word + i], words[i]);
  line(t, initiator_name(initiator), fmt::format("W {:<16} {}", std::string("flag ") + flag, w));
}

}  // namespace rtgs::platform

// Register and flag-buffer access trace (`--trace-mmio FILE`, docs/protocol.md "Register
// trace"): one line per register access, device state change and flag-buffer write, in
// simulated time, in a fixed format that a diff of two runs reads.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include <systemc>

namespace rtgs::platform {

class MmioTrace {
 public:
  /// Opens (truncates) `path`; throws std::runtime_error naming it when it cannot be written.
  explicit MmioTrace(const std::string& path);
  ~MmioTrace();
  MmioTrace(const MmioTrace&) = delete;
  MmioTrace& operator=(const MmioTrace&) = delete;

  /// A register access: `value` read or written, `after` the register's value once the policy
  /// applied (W1C, masks, hooks).
  void reg(const sc_core::sc_time& t, int initiator, bool write, const std::string& name, uint32_t value,
           uint32_t after);
  /// A state change of a device (`who`), e.g. "STATUS IDLE -> EXECUTING".
  void note(const sc_core::sc_time& t, const char* who, const std::string& text);
  /// A write to a flag buffer: its words from `first_word` (0 = seq, 1 frame, 2 iteration, 3 value).
  void flag(const sc_core::sc_time& t, int initiator, const char* flag, unsigned first_word, const uint32_t* words,
            unsigned n);

 private:
  void line(const sc_core::sc_time& t, const char* who, const std::string& rest);
  std::FILE* f_ = nullptr;
};

}  // namespace rtgs::platform

// Memory-mapped registers: objects with access policies (RO/WO/RW/W1C), reset values and
// writable masks, gathered in a TLM target that accepts only aligned 32-bit accesses and
// answers anything else with a TLM error response. Debug accesses bypass the policies.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_target_socket.h>

namespace rtgs::platform {

enum class Access { RO, WO, RW, W1C };
const char* access_name(Access a);

class Register {
 public:
  Register(std::string name, uint32_t offset, Access access, uint32_t reset, uint32_t mask, std::string desc);

  const std::string& name() const { return name_; }
  uint32_t offset() const { return offset_; }
  Access access() const { return access_; }
  uint32_t reset_value() const { return reset_; }
  uint32_t mask() const { return mask_; }
  const std::string& description() const { return desc_; }

  /// Hardware-side view: current value / set by the model (masked).
  uint32_t get() const { return value_; }
  /// The stored value by reference (the VCD traces it).
  const uint32_t& traced_value() const { return value_; }
  void set(uint32_t v) { value_ = v & mask_; }
  void reset() { value_ = reset_; }

  /// Bus write (after the policy has been applied): called with the new and old value.
  std::function<void(uint32_t new_value, uint32_t old_value)> on_write;
  /// Bus read hook (e.g. clear-on-read or live counters): returns the value to show.
  std::function<uint32_t(uint32_t value)> on_read;

  /// Bus-side operations implementing the policy; return false for an illegal access.
  bool bus_write(uint32_t data);
  bool bus_read(uint32_t& data);

 private:
  std::string name_;
  uint32_t offset_;
  Access access_;
  uint32_t reset_, mask_;
  std::string desc_;
  uint32_t value_;
};

class RegisterBlock : public sc_core::sc_module {
 public:
  tlm_utils::simple_target_socket<RegisterBlock> socket;

  RegisterBlock(sc_core::sc_module_name name, uint64_t size, sc_core::sc_time access_latency);

  /// Registers must stay alive as long as the block (members of the owning model).
  void add(Register& r);
  Register* find(uint32_t offset);
  Register* find(const std::string& name);
  const std::vector<Register*>& registers() const { return regs_; }
  void reset_all();

  /// VP instrumentation (--trace-mmio, the `mmio` log): every bus access once it is answered,
  /// at the initiator's time; `reg` is null for a refused one (then `why` says why).
  using Observer = std::function<void(const Register* reg, const tlm::tlm_generic_payload& tx, uint32_t value,
                                      const sc_core::sc_time& at, const char* why)>;
  void set_observer(Observer o) { observer_ = std::move(o); }

  struct Stats {
    uint64_t reads = 0, writes = 0, errors = 0;
  };
  const Stats& stats() const { return stats_; }

 private:
  void b_transport(tlm::tlm_generic_payload& tx, sc_core::sc_time& delay);
  unsigned transport_dbg(tlm::tlm_generic_payload& tx);

  uint64_t size_;
  sc_core::sc_time latency_;
  std::vector<Register*> regs_;
  std::map<uint32_t, Register*> by_offset_;
  Stats stats_;
  Observer observer_;
};

}  // namespace rtgs::platform

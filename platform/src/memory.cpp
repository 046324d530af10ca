#include "rtgs/platform/memory.hpp"

#include <cstring>

#include "rtgs/common/log.hpp"
#include "rtgs/platform/tlm_ext.hpp"

namespace rtgs::platform {

Memory::Memory(sc_core::sc_module_name name, uint64_t size_bytes, sc_core::sc_time read_latency,
               sc_core::sc_time write_latency, bool allow_dmi)
    : sc_module(name),
      socket("socket"),
      storage_(size_bytes, 0),
      read_latency_(read_latency),
      write_latency_(write_latency),
      allow_dmi_(allow_dmi) {
  socket.register_b_transport(this, &Memory::b_transport);
  socket.register_get_direct_mem_ptr(this, &Memory::get_direct_mem_ptr);
  socket.register_transport_dbg(this, &Memory::transport_dbg);
}

bool Memory::check(tlm::tlm_generic_payload& tx) {
  const uint64_t addr = tx.get_address();
  const uint64_t len = tx.get_data_length();
  if (tx.get_byte_enable_ptr() != nullptr) {
    tx.set_response_status(tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
    return false;
  }
  if (tx.get_streaming_width() < len) {
    tx.set_response_status(tlm::TLM_BURST_ERROR_RESPONSE);
    return false;
  }
  if (len == 0 || addr >= storage_.size() || len > storage_.size() - addr) {
    tx.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    return false;
  }
  if (!tx.is_read() && !tx.is_write()) {
    tx.set_response_status(tlm::TLM_COMMAND_ERROR_RESPONSE);
    return false;
  }
  return true;
}

void Memory::b_transport(tlm::tlm_generic_payload& tx, sc_core::sc_time& delay) {
  if (!check(tx)) {
    ++stats_.errors;
    rtgs::log::get(name())->debug("error response {} for {} bytes at 0x{:x}", tx.get_response_string(),
                                  tx.get_data_length(), tx.get_address());
    return;
  }
  const uint64_t addr = tx.get_address();
  const unsigned len = tx.get_data_length();
  const bool move = !platform::timing_only(tx);  // a timing-only transfer (a cache's fill, a unit's gather) moves no data
  if (tx.is_read()) {
    if (move) std::memcpy(tx.get_data_ptr(), storage_.data() + addr, len);
    delay += read_latency_;
    ++stats_.reads;
    stats_.bytes_read += len;
  } else {
    if (move) std::memcpy(storage_.data() + addr, tx.get_data_ptr(), len);
    delay += write_latency_;
    ++stats_.writes;
    stats_.bytes_written += len;
  }
  tx.set_dmi_allowed(allow_dmi_);
  tx.set_response_status(tlm::TLM_OK_RESPONSE);
}

bool Memory::get_direct_mem_ptr(tlm::tlm_generic_payload&, tlm::tlm_dmi& dmi) {
  if (!allow_dmi_) return false;
  dmi.set_dmi_ptr(storage_.data());
  dmi.set_start_address(0);
  dmi.set_end_address(storage_.size() - 1);
  dmi.set_read_latency(read_latency_);
  dmi.set_write_latency(write_latency_);
  dmi.allow_read_write();
  ++stats_.dmi_grants;
  return true;
}

unsigned Memory::transport_dbg(tlm::tlm_generic_payload& tx) {
  const uint64_t addr = tx.get_address();
  if (addr >= storage_.size()) return 0;
  const unsigned len = unsigned(std::min<uint64_t>(tx.get_data_length(), storage_.size() - addr));
  if (tx.is_read()) std::memcpy(tx.get_data_ptr(), storage_.data() + addr, len);
  else if (tx.is_write()) std::memcpy(storage_.data() + addr, tx.get_data_ptr(), len);
  else return 0;
  tx.set_response_status(tlm::TLM_OK_RESPONSE);
  return len;
}

}  // namespace rtgs::platform

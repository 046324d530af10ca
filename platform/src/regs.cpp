#include "rtgs/platform/regs.hpp"

#include <cstring>

#include <fmt/format.h>

#include "rtgs/common/log.hpp"

namespace rtgs::platform {

const char* access_name(Access a) {
  switch (a) {
    case Access::RO: return "RO";
    case Access::WO: return "WO";
    case Access::RW: return "RW";
    case Access::W1C: return "W1C";
  }
  return "?";
}

Register::Register(std::string name, uint32_t offset, Access access, uint32_t reset, uint32_t mask,
                   std::string desc)
    : name_(std::move(name)),
      offset_(offset),
      access_(access),
      reset_(reset & mask),
      mask_(mask),
      desc_(std::move(desc)),
      value_(reset & mask) {}

bool Register::bus_write(uint32_t data) {
  const uint32_t old = value_;
  switch (access_) {
    case Access::RO: return false;
    case Access::WO:
    case Access::RW: value_ = data & mask_; break;
    case Access::W1C: value_ = value_ & ~(data & mask_); break;
  }
  if (on_write) on_write(value_, old);
  return true;
}

bool Register::bus_read(uint32_t& data) {
  if (access_ == Access::WO) {
    data = 0;
    return true;
  }
  data = on_read ? (on_read(value_) & mask_) : value_;
  return true;
}

RegisterBlock::RegisterBlock(sc_core::sc_module_name name, uint64_t size, sc_core::sc_time access_latency)
    : sc_module(name), socket("socket"), size_(size), latency_(access_latency) {
  socket.register_b_transport(this, &RegisterBlock::b_transport);
  socket.register_transport_dbg(this, &RegisterBlock::transport_dbg);
}

void RegisterBlock::add(Register& r) {
  if (r.offset() % 4 != 0 || r.offset() + 4 > size_)
    throw std::invalid_argument(fmt::format("{}: register {} at bad offset 0x{:x}", name(), r.name(), r.offset()));
  if (!by_offset_.emplace(r.offset(), &r).second)
    throw std::invalid_argument(fmt::format("{}: register {} overlaps {}", name(), r.name(),
                                            by_offset_[r.offset()]->name()));
  regs_.push_back(&r);
}

Register* RegisterBlock::find(uint32_t offset) {
  auto it = by_offset_.find(offset);
  return it == by_offset_.end() ? nullptr : it->second;
}

Register* RegisterBlock::find(const std::string& n) {
  for (auto* r : regs_)
    if (r->name() == n) return r;
  return nullptr;
}

void RegisterBlock::reset_all() {
  for (auto* r : regs_) r->reset();
}

void RegisterBlock::b_transport(tlm::tlm_generic_payload& tx, sc_core::sc_time& delay) {
  auto fail = [&](tlm::tlm_response_status st, const char* why) {
    ++stats_.errors;
    rtgs::log::get(name())->warn("{} of {} bytes at offset 0x{:x}: {}", tx.is_read() ? "read" : "write",
                                 tx.get_data_length(), tx.get_address(), why);
    tx.set_response_status(st);
    if (observer_) observer_(nullptr, tx, 0, sc_core::sc_time_stamp() + delay, why);
  };
  const uint64_t off = tx.get_address();
  if (tx.get_byte_enable_ptr()) return fail(tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE, "byte enables not supported");
  if (tx.get_data_length() != 4 || tx.get_streaming_width() < 4)
    return fail(tlm::TLM_BURST_ERROR_RESPONSE, "registers take 4-byte accesses only");
  if (off % 4 != 0) return fail(tlm::TLM_ADDRESS_ERROR_RESPONSE, "misaligned register access");
  Register* r = find(uint32_t(off));
  if (!r) return fail(tlm::TLM_ADDRESS_ERROR_RESPONSE, "no register at this offset");
  uint32_t v = 0;
  if (tx.is_write()) {
    std::memcpy(&v, tx.get_data_ptr(), 4);
    if (!r->bus_write(v)) return fail(tlm::TLM_COMMAND_ERROR_RESPONSE, "write to a read-only register");
    ++stats_.writes;
  } else if (tx.is_read()) {
    r->bus_read(v);
    std::memcpy(tx.get_data_ptr(), &v, 4);
    ++stats_.reads;
  } else {
    return fail(tlm::TLM_COMMAND_ERROR_RESPONSE, "unsupported command");
  }
  delay += latency_;
  tx.set_response_status(tlm::TLM_OK_RESPONSE);
  if (observer_) observer_(r, tx, v, sc_core::sc_time_stamp() + delay, nullptr);
}

unsigned RegisterBlock::transport_dbg(tlm::tlm_generic_payload& tx) {
  if (tx.get_data_length() != 4 || tx.get_address() % 4) return 0;
  Register* r = find(uint32_t(tx.get_address()));
  if (!r) return 0;
  uint32_t v = r->get();
  if (tx.is_read()) std::memcpy(tx.get_data_ptr(), &v, 4);
  else if (tx.is_write()) { std::memcpy(&v, tx.get_data_ptr(), 4); r->set(v); }
  tx.set_response_status(tlm::TLM_OK_RESPONSE);
  return 4;
}

}  // namespace rtgs::platform

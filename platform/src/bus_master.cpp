#include "rtgs/platform/bus_master.hpp"

namespace rtgs::platform {

BusMaster::BusMaster(const std::string& owner, int initiator_id, int unit)
    : socket("bus"), owner_(owner) {
  ext_.id = initiator_id;
  ext_.unit = unit;
  qk_.reset();
}

tlm::tlm_response_status BusMaster::transport(tlm::tlm_command cmd, uint64_t addr, void* data, size_t len) {
  tlm::tlm_generic_payload tx;
  setup_payload(tx, cmd, addr, data, unsigned(len));
  tx.set_extension(&ext_);
  sc_core::sc_time delay = qk_.get_local_time();
  socket->b_transport(tx, delay);
  tx.clear_extension(&ext_);
  qk_.set(delay);
  if (auto_sync_ && qk_.need_sync()) qk_.sync();
  if (tx.is_response_error()) {
    ++stats_.errors;
  } else if (cmd == tlm::TLM_READ_COMMAND) {
    ++stats_.reads;
    stats_.bytes_read += len;
  } else {
    ++stats_.writes;
    stats_.bytes_written += len;
  }
  return tx.get_response_status();
}

tlm::tlm_response_status BusMaster::try_read(uint64_t addr, void* dst, size_t len) {
  return transport(tlm::TLM_READ_COMMAND, addr, dst, len);
}
tlm::tlm_response_status BusMaster::try_write(uint64_t addr, const void* src, size_t len) {
  return transport(tlm::TLM_WRITE_COMMAND, addr, const_cast<void*>(src), len);
}

void BusMaster::read(uint64_t addr, void* dst, size_t len) {
  tlm::tlm_generic_payload tx;
  setup_payload(tx, tlm::TLM_READ_COMMAND, addr, dst, unsigned(len));
  auto st = try_read(addr, dst, len);
  if (st != tlm::TLM_OK_RESPONSE) {
    tx.set_response_status(st);
    throw BusError(owner_, tx);
  }
}

void BusMaster::write(uint64_t addr, const void* src, size_t len) {
  tlm::tlm_generic_payload tx;
  setup_payload(tx, tlm::TLM_WRITE_COMMAND, addr, const_cast<void*>(src), unsigned(len));
  auto st = try_write(addr, src, len);
  if (st != tlm::TLM_OK_RESPONSE) {
    tx.set_response_status(st);
    throw BusError(owner_, tx);
  }
}

uint32_t BusMaster::read32(uint64_t addr) {
  uint32_t v = 0;
  read(addr, &v, 4);
  return v;
}
void BusMaster::write32(uint64_t addr, uint32_t v) { write(addr, &v, 4); }

void BusMaster::advance(const sc_core::sc_time& d) {
  qk_.inc(d);
  if (auto_sync_ && qk_.need_sync()) qk_.sync();
}
void BusMaster::sync() { qk_.sync(); }
sc_core::sc_time BusMaster::now() const { return qk_.get_current_time(); }

}  // namespace rtgs::platform

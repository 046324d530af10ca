#include "rtgs/platform/bus_master.hpp"

#include <algorithm>

#include "rtgs/platform/sim_stats.hpp"

namespace rtgs::platform {

BusMaster::BusMaster(const std::string& owner, int initiator_id, int unit)
    : socket("bus"), owner_(owner) {
  ext_.id = initiator_id;
  ext_.unit = unit;
  qk_.reset();
  socket.register_invalidate_direct_mem_ptr(this, &BusMaster::invalidate);
  socket.register_nb_transport_bw(this, &BusMaster::nb_transport_bw);
}

tlm::tlm_response_status BusMaster::transport(tlm::tlm_command cmd, uint64_t addr, void* data, size_t len,
                                              bool timing_only, bool sync) {
  tlm::tlm_generic_payload tx;
  setup_payload(tx, cmd, addr, data, unsigned(len));
  tx.set_extension(&ext_);
  TimingOnlyExtension marker;
  if (timing_only) tx.set_extension(&marker);
  sc_core::sc_time delay = qk_.get_local_time();
  ++sim_counters().transactions;
  socket->b_transport(tx, delay);
  if (timing_only) tx.clear_extension(&marker);
  tx.clear_extension(&ext_);
  qk_.set(delay);
  if (sync) sync_if_needed();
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
  const auto st = try_read(addr, dst, len);
  if (st != tlm::TLM_OK_RESPONSE) throw_error(tlm::TLM_READ_COMMAND, addr, len, st);
}

void BusMaster::write(uint64_t addr, const void* src, size_t len) {
  const auto st = try_write(addr, src, len);
  if (st != tlm::TLM_OK_RESPONSE) throw_error(tlm::TLM_WRITE_COMMAND, addr, len, st);
}

void BusMaster::sync_if_needed() {
  if (auto_sync_ && qk_.need_sync()) {
    ++sim_counters().waits;
    qk_.sync();
  }
}

void BusMaster::throw_error(tlm::tlm_command cmd, uint64_t addr, size_t len, tlm::tlm_response_status st) {
  tlm::tlm_generic_payload tx;
  setup_payload(tx, cmd, addr, nullptr, unsigned(len));
  tx.set_response_status(st);
  throw BusError(owner_, tx);
}

uint8_t* BusMaster::direct(uint64_t addr, size_t len, bool write) {
  if (len == 0) return nullptr;
  const uint64_t last = addr + len - 1;
  for (const auto& d : dmi_)
    if (d.get_start_address() <= addr && last <= d.get_end_address() &&
        (write ? d.is_write_allowed() : d.is_read_allowed()))
      return d.get_dmi_ptr() + (addr - d.get_start_address());
  tlm::tlm_generic_payload tx;
  setup_payload(tx, write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND, addr, nullptr, unsigned(len));
  tx.set_extension(&ext_);
  tlm::tlm_dmi d;
  const bool granted = socket->get_direct_mem_ptr(tx, d);
  tx.clear_extension(&ext_);
  if (!granted || d.get_start_address() > addr || last > d.get_end_address() ||
      !(write ? d.is_write_allowed() : d.is_read_allowed()))
    return nullptr;
  if (dmi_.size() >= 16) dmi_.clear();
  dmi_.push_back(d);
  return d.get_dmi_ptr() + (addr - d.get_start_address());
}

void BusMaster::invalidate(sc_dt::uint64 start, sc_dt::uint64 end) {
  dmi_.erase(std::remove_if(dmi_.begin(), dmi_.end(),
                            [&](const tlm::tlm_dmi& d) { return d.get_start_address() <= end && start <= d.get_end_address(); }),
             dmi_.end());
}

void BusMaster::read_direct(uint64_t addr, size_t len, const std::function<void(const uint8_t*)>& consume) {
  const uint8_t* p = direct(addr, len, false);
  if (p == nullptr) {
    if (fallback_.size() < len) fallback_.resize(len);
    read(addr, fallback_.data(), len);
    consume(fallback_.data());
    return;
  }
  const auto st = transport(tlm::TLM_READ_COMMAND, addr, fallback_.data(), len, /*timing_only=*/true, /*sync=*/false);
  if (st != tlm::TLM_OK_RESPONSE) throw_error(tlm::TLM_READ_COMMAND, addr, len, st);
  consume(p);  // memory as of the transaction (nothing else has run since)
  sync_if_needed();
}

void BusMaster::write_direct(uint64_t addr, size_t len, const std::function<void(uint8_t*)>& produce) {
  uint8_t* p = direct(addr, len, true);
  if (p == nullptr) {
    if (fallback_.size() < len) fallback_.resize(len);
    produce(fallback_.data());
    write(addr, fallback_.data(), len);
    return;
  }
  // Checked before the data lands: an error response must leave memory as it was.
  const auto st = transport(tlm::TLM_WRITE_COMMAND, addr, fallback_.data(), len, /*timing_only=*/true, /*sync=*/false);
  if (st != tlm::TLM_OK_RESPONSE) throw_error(tlm::TLM_WRITE_COMMAND, addr, len, st);
  produce(p);
  sync_if_needed();
}

void BusMaster::gather(tlm::tlm_command cmd, uint64_t base, const std::vector<GatherPiece>& pieces, bool atomic,
                       const WalkMemoExtension* memo) {
  gather(cmd, base, pieces.data(), pieces.size(), atomic, memo);
}

void BusMaster::gather(tlm::tlm_command cmd, uint64_t base, const GatherPiece* pieces, size_t n, bool atomic,
                       const WalkMemoExtension* memo, const GatherSummary* summary) {
  if (n == 0) return;
  const GatherSummary sum = summary != nullptr ? *summary : summarize(pieces, n);
  const uint64_t extent = sum.extent, bytes = sum.bytes;
  tlm::tlm_generic_payload& tx = gather_tx_;
  if (fallback_.size() < 64) fallback_.resize(64);
  setup_payload(tx, cmd, base, fallback_.data(), unsigned(extent));  // timing-only: the buffer is never read
  tx.set_extension(&ext_);
  TimingOnlyExtension marker;
  tx.set_extension(&marker);
  gather_.view(pieces, n, sum);
  tx.set_extension(&gather_);
  AtomicExtension at;
  if (atomic) tx.set_extension(&at);
  WalkMemoExtension mm;
  if (memo != nullptr) {
    mm.copy_from(*memo);
    tx.set_extension(&mm);
  }
  sc_core::sc_time delay = qk_.get_local_time();
  ++sim_counters().transactions;
  socket->b_transport(tx, delay);
  if (memo != nullptr) tx.clear_extension(&mm);
  if (atomic) tx.clear_extension(&at);
  tx.clear_extension(&gather_);
  tx.clear_extension(&marker);
  tx.clear_extension(&ext_);
  qk_.set(delay);
  if (tx.is_response_error()) {
    ++stats_.errors;
    throw BusError(owner_, tx);
  }
  if (cmd == tlm::TLM_READ_COMMAND) {
    ++stats_.reads;
    stats_.bytes_read += bytes;
  } else {
    ++stats_.writes;
    stats_.bytes_written += bytes;
    if (atomic) stats_.atomics += n;
  }
  sync_if_needed();
}

void BusMaster::post(tlm::tlm_command cmd, uint64_t base, const GatherPiece* pieces, size_t n, bool need,
                     bool persistent, const WalkMemoExtension* memo, const GatherSummary* summary,
                     const SampledWalk* walk) {
  if (n == 0) return;
  if (qk_.get_local_time() > sc_core::SC_ZERO_TIME) sync();  // the request exists now, not earlier
  if (in_flight_ == kSlots) {
    const sc_core::sc_time t0 = sc_core::sc_time_stamp();
    while (in_flight_ == kSlots) sc_core::wait(slot_free_);
    slot_wait_ += sc_core::sc_time_stamp() - t0;
  }
  Slot* sp = nullptr;
  for (Slot& x : slots_)
    if (!x.busy) {
      sp = &x;
      break;
    }
  Slot& s = *sp;
  const GatherSummary sum = summary != nullptr ? *summary : summarize(pieces, n);
  if (persistent) {
    s.gather.view(pieces, n, sum);
    if (walk != nullptr) {
      s.walk = *walk;
      s.gather.set_walk(&s.walk);
    }
  } else {
    s.gather.own();
    s.gather.owned.assign(pieces, pieces + n);
  }
  if (fallback_.size() < 64) fallback_.resize(64);
  setup_payload(s.tx, cmd, base, fallback_.data(), unsigned(sum.extent));  // timing-only: never read
  s.tx.set_extension(&ext_);
  s.tx.set_extension(&s.marker);
  s.tx.set_extension(&s.gather);
  s.has_memo = memo != nullptr;
  if (s.has_memo) {
    s.memo.copy_from(*memo);
    s.tx.set_extension(&s.memo);
  }
  s.busy = true;
  s.need = need;
  s.bytes = sum.bytes;
  ++in_flight_;
  if (need) ++pending_;
  ++sim_counters().transactions;
  tlm::tlm_phase phase = tlm::BEGIN_REQ;
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  if (socket->nb_transport_fw(s.tx, phase, delay) == tlm::TLM_COMPLETED) respond(s, delay);  // answered at once
}

tlm::tlm_sync_enum BusMaster::nb_transport_bw(tlm::tlm_generic_payload& tx, tlm::tlm_phase& phase, sc_core::sc_time& delay) {
  if (phase != tlm::BEGIN_RESP) return tlm::TLM_ACCEPTED;  // (END_REQ: nothing to do)
  for (Slot& s : slots_)
    if (&s.tx == &tx) {
      respond(s, delay);
      break;
    }
  phase = tlm::END_RESP;
  return tlm::TLM_COMPLETED;
}

void BusMaster::respond(Slot& s, const sc_core::sc_time& delay) {
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  tlm::tlm_generic_payload& tx = s.tx;
  if (s.has_memo) tx.clear_extension(&s.memo);
  tx.clear_extension(&s.gather);
  tx.clear_extension(&s.marker);
  tx.clear_extension(&ext_);
  if (tx.is_response_error()) {
    ++stats_.errors;
    if (!failed_) failed_ = std::make_exception_ptr(BusError(owner_, tx));
  } else if (tx.get_command() == tlm::TLM_READ_COMMAND) {
    ++stats_.reads;
    stats_.bytes_read += s.bytes;
  } else {
    ++stats_.writes;
    stats_.bytes_written += s.bytes;
  }
  s.busy = false;
  --in_flight_;
  slot_free_.notify();
  if (!s.need) return;
  ready_ = std::max(ready_, now + delay);
  if (--pending_ == 0 && awaiting_) {  // the awaiting thread resumes when compute and data are done
    const sc_core::sc_time end = std::max(until_, ready_ + after_);
    awaited_.notify(end > now ? end - now : sc_core::SC_ZERO_TIME);
  }
}

sc_core::sc_time BusMaster::await(const sc_core::sc_time& compute, const sc_core::sc_time& after_data) {
  if (qk_.get_local_time() > sc_core::SC_ZERO_TIME) sync();
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  until_ = now + compute;
  after_ = after_data;
  if (ready_ < now) ready_ = now;
  if (pending_ > 0) {
    awaiting_ = true;
    sc_core::wait(awaited_);
    awaiting_ = false;
  } else {
    const sc_core::sc_time end = std::max(until_, ready_ + after_);
    if (end > now) sc_core::wait(end - now);
  }
  const sc_core::sc_time ready = ready_;
  ready_ = sc_core::SC_ZERO_TIME;
  if (failed_) {
    std::exception_ptr e = failed_;
    failed_ = nullptr;
    std::rethrow_exception(e);
  }
  return ready;
}

void BusMaster::read_functional(uint64_t addr, size_t len, const std::function<void(const uint8_t*)>& consume) {
  if (len == 0) return;
  if (const uint8_t* p = direct(addr, len, false)) return consume(p);
  if (fallback_.size() < len) fallback_.resize(len);
  tlm::tlm_generic_payload tx;
  setup_payload(tx, tlm::TLM_READ_COMMAND, addr, fallback_.data(), unsigned(len));
  if (socket->transport_dbg(tx) != len) {
    tx.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    throw BusError(owner_, tx);
  }
  consume(fallback_.data());
}

void BusMaster::write_functional(uint64_t addr, size_t len, const std::function<void(uint8_t*)>& produce) {
  if (len == 0) return;
  if (uint8_t* p = direct(addr, len, true)) return produce(p);
  if (fallback_.size() < len) fallback_.resize(len);
  produce(fallback_.data());
  tlm::tlm_generic_payload tx;
  setup_payload(tx, tlm::TLM_WRITE_COMMAND, addr, fallback_.data(), unsigned(len));
  if (socket->transport_dbg(tx) != len) {
    tx.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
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
  if (auto_sync_ && qk_.need_sync()) {
    ++sim_counters().waits;
    qk_.sync();
  }
}
void BusMaster::sync() {
  ++sim_counters().waits;
  qk_.sync();
}
sc_core::sc_time BusMaster::now() const { return qk_.get_current_time(); }

}  // namespace rtgs::platform

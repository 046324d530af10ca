// Initiator-side helper for every model that issues memory traffic (host CPU, SM stand-in,
// RTGS units): one TLM initiator socket, a quantum keeper (temporal decoupling), the
// initiator-id extension, and read/write helpers that throw BusError on error responses.
// Must be used from the owning module's SC_THREAD.
#pragma once

#include <array>
#include <cstdint>
#include <exception>
#include <functional>
#include <string>
#include <vector>

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/tlm_quantumkeeper.h>

#include "rtgs/platform/tlm_ext.hpp"

namespace rtgs::platform {

/// A flag buffer written with a wrong frame id (fault.corrupt_flag): the flag at `offset` of
/// frame `frame` carries frame + 1.
struct FlagFault {
  uint32_t offset = 0, frame = 0;
  bool on = false;
};

class BusMaster {
 public:
  using Socket = tlm_utils::simple_initiator_socket<BusMaster>;
  /// Fault injection (fault.corrupt_flag): the flags this initiator writes (write_flag).
  const FlagFault* flag_fault = nullptr;

  BusMaster(const std::string& owner, int initiator_id, int unit = -1);
  Socket socket;

  /// Timed burst read/write of len bytes (one b_transport); throws BusError on an error response.
  void read(uint64_t addr, void* dst, size_t len);
  void write(uint64_t addr, const void* src, size_t len);
  uint32_t read32(uint64_t addr);
  void write32(uint64_t addr, uint32_t v);
  /// Zero-copy variants for bulk data (DMA-style block moves): one timing-only b_transport —
  /// the same timing, cache traffic, statistics and errors as read()/write() — and the bytes
  /// taken from / put into memory in place through a DMI pointer: read_direct calls
  /// consume(bytes) after the transaction, write_direct calls produce(bytes) to fill memory
  /// before it (both before any synchronisation, i.e. at the transaction's time). Where memory
  /// grants no DMI they fall back to read()/write() through a buffer of this master.
  void read_direct(uint64_t addr, size_t len, const std::function<void(const uint8_t*)>& consume);
  void write_direct(uint64_t addr, size_t len, const std::function<void(uint8_t*)>& produce);
  /// Record-granular, timing-only traffic (the units' own transactions; the bytes themselves
  /// moved functionally): one b_transport covering [base, base + extent) that touches only
  /// `pieces` (offsets from base). Counts the pieces' bytes. Throws BusError on an error
  /// response. `atomic`: a write whose pieces are atomic read-modify-writes (AtomicExtension).
  void gather(tlm::tlm_command cmd, uint64_t base, const std::vector<GatherPiece>& pieces, bool atomic = false,
              const WalkMemoExtension* memo = nullptr);
  /// The same over a caller's array of n pieces (not copied: valid for the call); `summary`, if
  /// given, is theirs (summarize(pieces, n)), e.g. a fetch stream's precomputed prefix summary.
  void gather(tlm::tlm_command cmd, uint64_t base, const GatherPiece* pieces, size_t n, bool atomic = false,
              const WalkMemoExtension* memo = nullptr, const GatherSummary* summary = nullptr);
  /// Split transactions, for a target that serves requests in its own process (the Gaussian
  /// Sharing Cache): post() issues a gather now (nb_transport_fw, BEGIN_REQ; pending local time
  /// is waited first, so a request never carries a future time) and returns; the target answers
  /// with BEGIN_RESP when it has served it, the data's arrival annotated. `need`: the requester
  /// waits for these data in its next await(); otherwise the request is posted (a write nobody
  /// waits for). The pieces are copied unless `persistent` (valid until the response). At most
  /// kSlots requests are in flight; with all of them in flight post() waits for one. `walk`
  /// (copied; its lines, like persistent pieces, valid until the response): the pieces' walk
  /// through a set-sampled cache, worked out with them (SampledWalk).
  static constexpr size_t kSlots = 8;
  void post(tlm::tlm_command cmd, uint64_t base, const GatherPiece* pieces, size_t n, bool need, bool persistent = false,
            const WalkMemoExtension* memo = nullptr, const GatherSummary* summary = nullptr,
            const SampledWalk* walk = nullptr);
  void post(tlm::tlm_command cmd, uint64_t base, const std::vector<GatherPiece>& pieces, bool need) {
    post(cmd, base, pieces.data(), pieces.size(), need);
  }
  /// Wait until now + compute, and until after_data past the arrival of every needed request's
  /// data posted since the last await(). Returns when those data arrived (now if there were
  /// none). Throws BusError if one of the requests failed.
  sc_core::sc_time await(const sc_core::sc_time& compute, const sc_core::sc_time& after_data = sc_core::SC_ZERO_TIME);
  /// Time post() waited for a free slot so far.
  const sc_core::sc_time& slot_wait() const { return slot_wait_; }

  /// Functional (untimed, uncounted) access through DMI or debug transport, for the bytes whose
  /// timing other transactions carry; throws BusError when memory does not answer there.
  void read_functional(uint64_t addr, size_t len, const std::function<void(const uint8_t*)>& consume);
  void write_functional(uint64_t addr, size_t len, const std::function<void(uint8_t*)>& produce);
  /// Non-throwing variants for drivers: return the TLM response status.
  tlm::tlm_response_status try_read(uint64_t addr, void* dst, size_t len);
  tlm::tlm_response_status try_write(uint64_t addr, const void* src, size_t len);

  /// Local time: advance by d (no kernel interaction unless the quantum is exceeded).
  void advance(const sc_core::sc_time& d);
  /// Synchronise local time with the kernel (wait()).
  void sync();
  /// Current time as seen by this initiator (kernel time + local offset).
  sc_core::sc_time now() const;

  /// Off: transactions only accumulate local time and never wait(); the owner reads and
  /// clears it with take_local_time() (units whose memory time overlaps their compute).
  void set_auto_sync(bool on) { auto_sync_ = on; }
  sc_core::sc_time take_local_time() {
    sc_core::sc_time t = qk_.get_local_time();
    qk_.reset();
    return t;
  }

  struct Stats {
    uint64_t reads = 0, writes = 0, bytes_read = 0, bytes_written = 0, errors = 0;
    uint64_t atomics = 0;  ///< atomic RMWs (pieces of atomic requests; counted in writes too)
    uint64_t transactions() const { return reads + writes; }
    uint64_t bytes() const { return bytes_read + bytes_written; }
  };
  const Stats& stats() const { return stats_; }
  const std::string& owner() const { return owner_; }

 private:
  tlm::tlm_response_status transport(tlm::tlm_command cmd, uint64_t addr, void* data, size_t len,
                                     bool timing_only = false, bool sync = true);
  /// DMI pointer to [addr, addr + len) with the access needed, or nullptr.
  uint8_t* direct(uint64_t addr, size_t len, bool write);
  void invalidate(sc_dt::uint64 start, sc_dt::uint64 end);
  void throw_error(tlm::tlm_command cmd, uint64_t addr, size_t len, tlm::tlm_response_status st);
  void sync_if_needed();

  struct Slot {
    tlm::tlm_generic_payload tx;
    GatherExtension gather;
    WalkMemoExtension memo;
    SampledWalk walk;
    TimingOnlyExtension marker;
    bool busy = false, need = false, has_memo = false;
    uint64_t bytes = 0;
  };
  tlm::tlm_sync_enum nb_transport_bw(tlm::tlm_generic_payload& tx, tlm::tlm_phase& phase, sc_core::sc_time& delay);
  void respond(Slot& s, const sc_core::sc_time& delay);

  std::string owner_;
  InitiatorExtension ext_;
  tlm_utils::tlm_quantumkeeper qk_;
  Stats stats_;
  bool auto_sync_ = true;
  std::vector<tlm::tlm_dmi> dmi_;       // granted regions (dropped on invalidation)
  std::vector<uint8_t> fallback_;       // read_direct/write_direct without DMI
  GatherExtension gather_;              // gather(): its pieces (reused)
  tlm::tlm_generic_payload gather_tx_;  // gather(): its payload (reused: no allocation per call)
  // Split transactions: the slots, the needed requests still unanswered, their data's latest
  // arrival, and an await() in progress (woken once, at the time it ends).
  std::array<Slot, kSlots> slots_;
  size_t in_flight_ = 0;
  sc_core::sc_event slot_free_, awaited_;
  size_t pending_ = 0;
  sc_core::sc_time ready_, until_, after_;
  bool awaiting_ = false;
  sc_core::sc_time slot_wait_;
  std::exception_ptr failed_;
};

}  // namespace rtgs::platform

// Timing-only set-associative cache (TLM-2.0 LT) for the shared L2 and the Gaussian Sharing
// Cache: LRU, write-back + write-allocate tags; data lives downstream; burst fills/write-backs.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include <systemc>
#include <tlm>
#include <tlm_utils/multi_passthrough_target_socket.h>
#include <tlm_utils/simple_initiator_socket.h>

#include "rtgs/common/config.hpp"
#include "rtgs/platform/tlm_ext.hpp"

namespace spdlog {
class logger;
}

namespace rtgs::platform {

struct CacheParams {
  uint64_t size_bytes = 0;
  unsigned line_bytes = 64;
  unsigned ways = 1;
  sc_core::sc_time hit_latency;    // tag + data access of the first line
  sc_core::sc_time line_interval;  // each further line of the same request (pipelined)
  bool allow_dmi = true;           // forward upstream DMI requests downstream
  /// Request ports (0: unlimited, no port occupancy). Each request occupies the earliest-free
  /// port for ceil(lines * line_bytes / bytes_per_cycle) periods of `cycle`; a request finding
  /// every port busy waits (counted in Stats::port_wait).
  unsigned ports = 0;
  unsigned bytes_per_cycle = 64;
  sc_core::sc_time cycle = sc_core::sc_time(2, sc_core::SC_NS);
  /// Atomic read-modify-write requests (AtomicExtension): executed here on `atomic_units`
  /// units of `atomic_rmw` each (the L2), or passed downstream unchanged (false: the Gaussian
  /// Sharing Cache in front of the L2).
  bool execute_atomics = false;
  /// Memoised gathers (WalkMemoExtension): false = exact (each replayed line is checked and
  /// refreshed); true = the replayed lines are counted as hits without a lookup (a stream's
  /// lines assumed resident for the rest of its generation; sim.gsc_model = shared).
  bool credit_replays = false;
  /// Set sampling (sim.memory_sample, a power of two; 1 = every line): only the lines whose
  /// 128-byte granule index is a multiple of `sample` are simulated (tags, LRU, fills, write-
  /// backs); they are whole sets, so each sampled set sees exactly its real traffic. Fills and
  /// write-backs name the sampled lines with weight `sample`; statistics of lines are of the
  /// sampled ones (rates are unbiased estimates), bytes are scaled. Requires line_bytes <= 128
  /// dividing it and sets x line_bytes a multiple of sample x 128.
  unsigned sample = 1;
  unsigned atomic_units = 16;
  sc_core::sc_time atomic_rmw = sc_core::sc_time(8, sc_core::SC_NS);
};

/// Timing rule for one b_transport of L lines arriving at t = sc_time_stamp() + delay:
///   hit path   : t + hit_latency + (L - 1) * line_interval  (one pipelined pass over the lines)
///   misses     : lines that miss are allocated (LRU victim, invalid ways first). Contiguous
///                runs of missing lines that need data are fetched with ONE downstream read
///                burst each, issued at t + hit_latency in address order. A write miss that
///                covers its whole line is allocated dirty without a fill.
///   write-backs: dirty victims, sorted and grouped into contiguous runs, one downstream write
///                burst per run, issued at t + hit_latency after the request's fills (write
///                buffer: they do not delay this request, only later DRAM traffic).
///   completion : max(hit path, latest fill completion); the delay is annotated to it.
///   ports      : with CacheParams::ports > 0, t is first moved to when the earliest-free port
///                is free, and the request occupies it for its lines' transfer time.
///   gathers    : a request with a GatherExtension walks only its pieces' lines (in piece order;
///                a line touched twice is a hit the second time); it must be timing-only.
///   atomics    : AtomicExtension + GatherExtension: each piece is one RMW (its lines walked as
///                a partial write: a miss fills). Executed with execute_atomics: a piece's RMW
///                starts at max(t + hit path, the fills, its unit free, the previous RMW to the
///                same address done) on the earliest-free of atomic_units units and lasts
///                atomic_rmw; completion = the last RMW's end. Otherwise passed downstream.
/// So a single-line read miss costs hit_latency + the downstream latency of a line fill.
/// The cache has no port occupancy between requests (an L2 with many slices is not the
/// bottleneck; the DRAM bus is). Fills and write-backs carry the requester's
/// InitiatorExtension, so downstream statistics are per initiator too.
/// Functional data: the original request's bytes move downstream through downstream DMI if
/// granted, else transport_dbg (no timing). Fills and write-backs move the current downstream
/// bytes (read before write), so they never change memory contents.
/// Requests the cache cannot walk (not read/write, byte enables, streaming width < length,
/// zero length) bypass the tags and go downstream unchanged (counted as `bypass`).
/// Errors from fills/write-backs, or a short functional access (TLM_ADDRESS_ERROR_RESPONSE),
/// are set on the original payload; lines allocated for a failed request are dropped.
class Cache : public sc_core::sc_module {
 public:
  tlm_utils::multi_passthrough_target_socket<Cache> socket;  // upstream (one or more initiators)
  tlm_utils::simple_initiator_socket<Cache> mem;             // downstream (DRAM or next level)

  /// Throws std::invalid_argument unless size_bytes is a positive multiple of line_bytes * ways.
  Cache(sc_core::sc_module_name name, uint64_t size_bytes, unsigned line_bytes, unsigned ways,
        sc_core::sc_time hit_latency, bool allow_dmi = true,
        sc_core::sc_time line_interval = sc_core::SC_ZERO_TIME);
  Cache(sc_core::sc_module_name name, const CacheParams& p);
  /// Ports, bandwidth and atomic units of `p` (the constructor taking CacheParams calls it).
  void set_port_params(const CacheParams& p);
  ~Cache() override;

  /// cfg.l2.* / cfg.gcache.*: hit latency = hit_cycles clock periods (cfg.clock.freq_mhz),
  /// line interval = one clock period, allow_dmi = cfg.sim.dmi.
  static CacheParams l2_params(const Config& cfg);
  static CacheParams gcache_params(const Config& cfg);

  struct InitiatorStats {
    uint64_t accesses = 0;                    // b_transport requests walked through the tags
    uint64_t line_hits = 0, line_misses = 0;  // per line touched
    uint64_t evictions = 0;                   // valid lines replaced
    uint64_t writebacks = 0;                  // dirty lines written back (evictions and flush)
    uint64_t bytes_read = 0, bytes_written = 0;
    double hit_rate() const {
      const uint64_t n = line_hits + line_misses;
      return n ? double(line_hits) / double(n) : 0.0;
    }
  };
  struct Stats {
    InitiatorStats total;
    /// Index: InitiatorId (host, sm, rtgs); the last slot collects unknown ids and flush().
    std::array<InitiatorStats, kInitCount + 1> per_initiator{};
    uint64_t fill_bursts = 0, fill_bytes = 0;
    uint64_t writeback_bursts = 0, writeback_bytes = 0;
    uint64_t bypass = 0, errors = 0;
    uint64_t dmi_grants = 0, dmi_refusals = 0;         // upstream get_direct_mem_ptr
    uint64_t gathers = 0, gather_pieces = 0;           // gather requests and their pieces
    unsigned sample = 1;                               // set sampling factor (line counts are of sampled lines)
    uint64_t memo_lines = 0;                           // lines of memoised gathers replayed (walk shortcut)
    uint64_t sampled_walks = 0;                        // gathers walked from their SampledWalk (walk shortcut)
    uint64_t atomic_ops = 0, atomic_conflicts = 0;     // RMWs executed; those that waited for an earlier RMW to their address
    uint64_t atomics_forwarded = 0;                    // atomic requests passed downstream
    sc_core::sc_time port_wait;                        // summed waiting for a free port
    sc_core::sc_time port_busy;                        // summed port occupancy (all ports)
    sc_core::sc_time atomic_wait;                      // summed waiting of RMWs (units and addresses)
    uint64_t functional_dmi = 0, functional_dbg = 0;   // how request data moved downstream
    static size_t slot(int id) { return id >= 0 && id < kInitCount ? size_t(id) : size_t(kInitCount); }
    const InitiatorStats& initiator(int id) const { return per_initiator[slot(id)]; }
  };
  const Stats& stats() const { return stats_; }
  /// Monotonic line hit / miss counters (all initiators), suitable for sc_trace.
  const uint64_t& hit_counter() const { return stats_.total.line_hits; }
  const uint64_t& miss_counter() const { return stats_.total.line_misses; }

  /// Write back every dirty line (contiguous runs as one burst each) starting at
  /// sc_time_stamp() + delay; lines stay valid and become clean. `delay` is annotated to the
  /// last write-back's completion. Returns the first error response, TLM_OK_RESPONSE if none.
  tlm::tlm_response_status flush(sc_core::sc_time& delay);
  /// Drop every line without write-back.
  void invalidate();

  /// Upstream DMI switch; turning it off invalidates pointers handed out upstream.
  void set_allow_dmi(bool allow);
  bool allow_dmi() const { return allow_dmi_; }

  /// Host-speed switch (default on): a request covering every set at least `ways` times takes
  /// the streaming walk, an exact shortcut of the per-line walk (same tags, LRU order, dirty
  /// bits, statistics, fills, write-backs and timing). Off: always the per-line walk (tests).
  void set_streaming_walk(bool on) { streaming_walk_ = on; }

  /// Tag inspection (no side effects, no LRU update).
  bool contains(uint64_t addr) const;
  bool is_dirty(uint64_t addr) const;

  uint64_t size_bytes() const { return uint64_t(sets_) * ways_ * line_bytes_; }
  unsigned line_bytes() const { return line_bytes_; }
  unsigned ways() const { return ways_; }
  uint64_t sets() const { return sets_; }
  sc_core::sc_time hit_latency() const { return hit_latency_; }
  sc_core::sc_time line_interval() const { return line_interval_; }
  unsigned ports() const { return unsigned(port_free_.size()); }
  /// Which lines this cache simulates (for a requester's SampledWalk; line_bytes 0 when its
  /// line size is not a power of two).
  const LineSampling& line_sampling() const { return sampling_; }

 protected:
  /// Serves one request now (+ delay): the tag walk, fills, write-backs and the completion
  /// offset annotated to `delay`. Virtual: the Gaussian Sharing Cache queues requests for its
  /// port processes, which call Cache::b_transport to serve them.
  virtual void b_transport(int id, tlm::tlm_generic_payload& tx, sc_core::sc_time& delay);
  /// Split transactions (BusMaster::post): here served at once and completed on the return path
  /// (TLM_COMPLETED, the completion annotated); the Gaussian Sharing Cache queues them instead.
  virtual tlm::tlm_sync_enum nb_transport_fw(int id, tlm::tlm_generic_payload& tx, tlm::tlm_phase& phase,
                                             sc_core::sc_time& delay);
  /// External port arbitration (a subclass's port processes are the ports): requests are not
  /// booked on port free times here; each one's port occupancy is left in last_occupancy().
  void set_external_ports(bool on) { external_ports_ = on; }
  const sc_core::sc_time& last_occupancy() const { return last_occupancy_; }
  /// Time a request waited for a port (external arbitration counts it).
  void add_port_wait(const sc_core::sc_time& t) { stats_.port_wait += t; }

 private:
  static constexpr uint64_t kInvalid = ~uint64_t(0);  // tag of an empty way
  static constexpr size_t kNone = ~size_t(0);
  struct Run {
    uint64_t first, count;  // line index, lines
  };

  bool get_direct_mem_ptr(int id, tlm::tlm_generic_payload& tx, tlm::tlm_dmi& dmi);
  unsigned transport_dbg(int id, tlm::tlm_generic_payload& tx);
  void invalidate_direct_mem_ptr(sc_dt::uint64 start, sc_dt::uint64 end);

  /// Way index (set * ways + way) holding `line`, or kNone.
  size_t find(uint64_t line) const;
  /// Tags of set `set` (first way index set * ways): the way holding `line` (returns true), else
  /// `slot` = the victim: the first empty way, or the least recently used.
  bool lookup(uint64_t line, size_t set, size_t& slot) const;
  struct WalkCounts {
    uint64_t hits = 0, misses = 0, evictions = 0;
    uint64_t lines = 0;  ///< lines the request touches (sampled or not)
  };
  /// Walk memos (WalkMemoExtension): per stream key, the lines walked so far and their slots,
  /// and where each piece's lines end.
  struct Memo {
    uint64_t generation = ~uint64_t(0);
    std::vector<uint64_t> line;
    std::vector<uint32_t> slot;
    std::vector<uint32_t> piece_end;
    std::vector<uint64_t> total_end;  ///< lines touched (sampled or not) up to each piece
  };
  std::vector<Memo> memos_;
  /// Per-line walk of lines [first, last] (fills_, victims_, allocated_ filled).
  void walk_lines(uint64_t first, uint64_t last, bool write, uint64_t addr, unsigned len, WalkCounts& c);
  static constexpr uint64_t kNoLine = ~uint64_t(0);
  /// The same over the lines of every piece at base_addr + offset, in order (a gather).
  void walk_pieces(const GatherPiece* pieces, size_t n, uint64_t base_addr, bool write, WalkCounts& c,
                   uint64_t first0 = kNoLine, uint64_t last0 = kNoLine, Memo* record = nullptr);
  /// A line not in its predicted slot: the lookup, the hint and, on a miss, the allocation in
  /// `slot` (the walk's LRU stamp in `stamp`). True on a hit.
  bool resolve(uint64_t line, size_t set, size_t& slot, bool write, uint64_t addr, unsigned len, uint64_t& stamp,
               WalkCounts& c);
  /// A read gather's precomputed walk (SampledWalk): its sampled lines, then its counts.
  void walk_sampled(const SampledWalk& w, WalkCounts& c);
  /// A memoised read gather: replay, then walk (and record) the new pieces.
  void walk_memo(const WalkMemoExtension& m, const GatherPiece* pieces, size_t n, uint64_t base_addr, WalkCounts& c);
  /// A missing line allocated in `slot` (the victim): eviction, write-back, fill bookkeeping.
  void miss(uint64_t line, size_t slot, bool write, uint64_t addr, unsigned len, WalkCounts& c);
  /// The same result for a request of at least sets * ways lines, set by set (see cache.cpp).
  void walk_streaming(uint64_t first, uint64_t last, bool write, uint64_t addr, unsigned len, WalkCounts& c);
  void clear_way(size_t i) {
    tag_[i] = kInvalid;
    lru_[i] = 0;
    dirty_[i] = 0;
  }
  /// One timing transaction downstream carrying current memory contents; returns its status.
  tlm::tlm_response_status burst(tlm::tlm_command cmd, uint64_t first_line, uint64_t lines, sc_core::sc_time& delay,
                                 const InitiatorExtension* who);
  /// Runs of lines downstream as one transaction (a gather when there are several).
  tlm::tlm_response_status bursts(tlm::tlm_command cmd, const Run* runs, size_t n, sc_core::sc_time& delay,
                                  const InitiatorExtension* who);
  tlm::tlm_response_status write_back_runs(std::vector<uint64_t>& victims, const sc_core::sc_time& issue,
                                           const InitiatorExtension* who, sc_core::sc_time& done);
  enum class Moved { kFailed, kDmi, kDebug };
  /// Move the request's bytes downstream functionally (DMI or debug transport).
  /// The request's data movement (DMI, else debug transport); check_only: only whether
  /// memory answers there (timing-only requests, write-back bursts), nothing moves.
  Moved functional(tlm::tlm_command cmd, uint64_t addr, unsigned char* data, unsigned len, bool check_only = false);
  const tlm::tlm_dmi* dmi_for(uint64_t addr, unsigned len, bool write);

  uint64_t sets_;
  unsigned line_bytes_, ways_;
  sc_core::sc_time hit_latency_, line_interval_;
  bool allow_dmi_;
  bool dmi_forwarded_ = false;
  // Tag store, sets_ * ways_ ways (structure of arrays: the tag scan touches only tag_).
  std::vector<uint64_t> tag_;  // line index (address / line_bytes), kInvalid when empty
  std::vector<uint64_t> lru_;  // last-use stamp (0 when empty; stamps start at 1)
  std::vector<uint8_t> dirty_;
  uint64_t stamp_ = 0;
  // Way prediction (host speed only): the way a line was last placed in, indexed by the line's
  // low bits; lookup() checks that way first and scans the set only when it does not match.
  std::vector<uint8_t> hint_;
  uint64_t hint_mask_ = 0;
  /// (a way index, truncated to 8 bits: always < ways, a mere mispredict beyond 256 ways)
  void set_hint(uint64_t line, size_t slot, size_t base) { hint_[size_t(line & hint_mask_)] = uint8_t((slot - base) & 0xff); }
  /// line % sets_ without a division (Lemire's fastmod for 32-bit operands; lines of a 1 GiB
  /// window are far below 2^32), the division otherwise.
  size_t set_of(uint64_t line) const {
    if (line >> 32) return size_t(line % sets_);
    __extension__ typedef unsigned __int128 u128;
    const uint64_t low = sets_magic_ * line;
    return size_t((static_cast<u128>(low) * sets_) >> 64);
  }
  uint64_t sets_magic_ = 0;
  int line_shift_ = 0;  ///< log2(line_bytes_), or -1 when it is not a power of two
  uint64_t line_of(uint64_t addr) const { return line_shift_ >= 0 ? addr >> line_shift_ : addr / line_bytes_; }

  std::vector<tlm::tlm_dmi> dmi_regions_;  // downstream DMI for the functional path
  std::vector<std::pair<uint64_t, uint64_t>> dmi_refused_;
  std::vector<uint8_t> scratch_;  // burst buffer (timing-only bursts: never read)
  std::vector<uint8_t> check_;    // functional(check_only) without DMI
  // per-request work lists, kept to avoid reallocation
  std::vector<Run> fills_, runs_;
  tlm::tlm_generic_payload down_tx_;  // downstream transfers (reused: no allocation per request)
  GatherExtension down_gather_;
  std::vector<uint64_t> victims_, allocated_;
  std::vector<uint64_t> hit_bits_, merged_;  // streaming walk
  std::vector<uint64_t> sort_scratch_;
  std::vector<size_t> order_;
  bool streaming_walk_ = true;
  // Ports (empty: unlimited) and the atomic units (L2).
  std::vector<sc_core::sc_time> port_free_;
  bool external_ports_ = false;
  sc_core::sc_time last_occupancy_;
  unsigned bytes_per_cycle_ = 64;
  sc_core::sc_time cycle_;
  bool execute_atomics_ = false;
  bool credit_replays_ = false;
  uint32_t sample_mask_ = 0;  // sample - 1
  uint32_t sample_ = 1;
  LineSampling sampling_;  // what line_sampling() reports (set with the sampling)
  unsigned granule_shift_ = 0;  // log2(128 / line_bytes_) with sampling
  bool sampled_line(uint64_t line) const { return ((line >> granule_shift_) & sample_mask_) == 0; }
  sc_core::sc_time atomic_rmw_;
  std::vector<uint64_t> atomic_free_;  // the atomic units' free times (sc_time values), a min-heap
  // The end (sc_time value) of the last RMW per address, for the addresses whose RMW may still be in
  // flight: open addressing with linear probing; an entry that ended by now counts as absent
  // (every later RMW starts at now or after) and its slot is reused; rebuilt when half full.
  struct AtomicSlot {
    uint64_t addr = 0, end = 0;
    bool used = false;
  };
  std::vector<AtomicSlot> atomic_addr_;
  size_t atomic_used_ = 0;  // slots ever used since the last rebuild
  /// The slot of `a` (found, or the one to take for it), given the current time.
  AtomicSlot& atomic_slot(uint64_t a, uint64_t now);
  void atomic_rebuild(uint64_t now);
  /// The request's start time after port arbitration (t: its arrival as an offset to now).
  sc_core::sc_time take_port(const sc_core::sc_time& t, uint64_t lines);
  /// RMW timing of an atomic request whose lines were walked; returns the last RMW's end.
  sc_core::sc_time execute_atomic(const GatherExtension& g, uint64_t base, const sc_core::sc_time& ready);

  Stats stats_;
  std::shared_ptr<spdlog::logger> log_;
};

}  // namespace rtgs::platform

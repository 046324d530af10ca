// TLM-2.0 helpers shared by every platform model: the initiator-id extension that lets
// targets (router, L2, DRAM) keep statistics per initiator, and a small blocking-access
// helper so models and tests never build generic payloads by hand.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <systemc>
#include <tlm>

namespace rtgs::platform {

/// Who issued a transaction. Initiators attach it once per payload; targets read it with
/// initiator_of(tx). Unknown initiators report id kNoInitiator.
enum InitiatorId : int {
  kInitHost = 0,       // host CPU thread (driver)
  kInitSm = 1,         // SM stand-in (firmware kernels)
  kInitRtgs = 2,       // RTGS accelerator (its units' traffic)
  kInitCount = 3,
  kNoInitiator = -1
};
const char* initiator_name(int id);

class InitiatorExtension : public tlm::tlm_extension<InitiatorExtension> {
 public:
  int id = kNoInitiator;
  int unit = -1;  // optional sub-unit (e.g. RE index) for finer statistics
  tlm::tlm_extension_base* clone() const override {
    auto* e = new InitiatorExtension;
    e->id = id;
    e->unit = unit;
    return e;
  }
  void copy_from(const tlm::tlm_extension_base& other) override {
    const auto& o = static_cast<const InitiatorExtension&>(other);
    id = o.id;
    unit = o.unit;
  }
};

/// Marks a transaction whose data need not move: the caches' line fills and write-backs (the
/// caches hold tags only; the request's own data goes down functionally). Targets do all of a
/// normal transaction's checks, timing and statistics but leave the data buffer alone (it is
/// scratch: a write carries no data; what memory holds is already current).
class TimingOnlyExtension : public tlm::tlm_extension<TimingOnlyExtension> {
 public:
  /// Lines it stands for per line it names: a set-sampled cache's fills and write-backs name the
  /// sampled lines only (sim.memory_sample); targets scale occupancy and byte counts by it.
  uint32_t weight = 1;
  tlm::tlm_extension_base* clone() const override {
    auto* e = new TimingOnlyExtension;
    e->weight = weight;
    return e;
  }
  void copy_from(const tlm::tlm_extension_base& o) override { weight = static_cast<const TimingOnlyExtension&>(o).weight; }
};

/// The request weight of a transaction (1 unless a sampled cache sent it).
inline uint32_t weight_of(const tlm::tlm_generic_payload& tx) {
  const TimingOnlyExtension* e = nullptr;
  tx.get_extension(e);
  return e ? e->weight : 1u;
}

/// A gather (or scatter) request: the payload covers [address, address + data_length) and the
/// access touches only the listed pieces, given as offsets from the payload address (so address
/// translation of the payload carries them along). Caches walk just the pieces' lines; used with
/// TimingOnlyExtension for the units' record-granular traffic (the data moves functionally).
struct GatherPiece {
  uint64_t offset;
  uint32_t len;
};
/// Appends a piece field by field: push_back({offset, len}) builds the piece on the stack and
/// reloads it with one 16-byte load from two smaller stores (a store-forwarding stall per piece).
inline void push_piece(std::vector<GatherPiece>& v, uint64_t offset, uint32_t len) {
  GatherPiece& p = v.emplace_back();  // (inline; resize(size + 1) would call out per piece)
  p.offset = offset;
  p.len = len;
}
/// What a list of pieces moves (bytes), how far it reaches (extent: the largest offset + len)
/// and whether a piece is empty: computed once per list (or per prefix of a fixed stream, see
/// build_fetch_stream) so initiator and targets need not walk the pieces again for it.
struct GatherSummary {
  uint64_t bytes = 0;
  uint64_t extent = 0;
  bool empty_piece = false;
  void add(const GatherPiece& p) {
    bytes += p.len;
    extent = std::max<uint64_t>(extent, p.offset + p.len);
    empty_piece |= p.len == 0;
  }
};
inline GatherSummary summarize(const GatherPiece* p, size_t n) {
  GatherSummary s;
  for (size_t i = 0; i < n; ++i) s.add(p[i]);
  return s;
}
/// How a set-sampled cache picks the lines it simulates (Cache::line_sampling): a line is walked
/// when its 128-byte granule's index is a multiple of `sample` (every line when sample is 1).
struct LineSampling {
  uint32_t line_bytes = 0;  ///< 0: unusable (a line size that is not a power of two)
  uint32_t sample = 1;
  unsigned line_shift = 0, granule_shift = 0;
  bool sampled(uint64_t line) const { return ((line >> granule_shift) & (uint64_t(sample) - 1)) == 0; }
  bool operator==(const LineSampling& o) const {
    return line_bytes == o.line_bytes && sample == o.sample && granule_shift == o.granule_shift;
  }
};
/// A read gather's walk through a set-sampled cache, worked out once with its pieces: the sampled
/// lines in walk order, a line repeated at once dropped (a certain hit), the lines of all pieces
/// (the walk's line count) and the dropped repeats (hits). The cache that matches `sampling` and
/// `base` (the payload address) walks `lines` instead of the pieces: the same state, counts and
/// timing, without the per-piece test of the pieces in unsampled granules.
struct SampledWalk {
  const uint64_t* lines = nullptr;
  size_t n = 0;
  uint64_t all_lines = 0, repeats = 0;
  uint64_t base = 0;
  LineSampling sampling;
};
/// Builds a gather's SampledWalk: its pieces added in order, walked as the cache walks them.
struct SampledLines {
  std::vector<uint64_t> lines;  ///< [0, n) in use (the vector is kept at its largest size)
  size_t n = 0;
  uint64_t last = ~uint64_t{0};
  uint32_t all = 0, rep = 0;  ///< lines of all pieces; repeats dropped
  void clear() {
    n = 0;
    last = ~uint64_t{0};
    all = rep = 0;
  }
  /// A piece at absolute address `addr` (len > 0).
  void add(uint64_t addr, uint32_t len, const LineSampling& s) {
    const uint64_t first = addr >> s.line_shift, end = (addr + len - 1) >> s.line_shift;
    all += uint32_t(end - first + 1);
    if (n + (end - first) + 1 > lines.size()) lines.resize(2 * (n + (end - first) + 1));
    for (uint64_t l = first; l <= end; ++l) {
      if (!s.sampled(l)) continue;
      if (l == last) ++rep;
      else lines[n++] = l;
      last = l;
    }
  }
};
class GatherExtension : public tlm::tlm_extension<GatherExtension> {
 public:
  /// The pieces: `owned`, or a caller's array named by view() (valid during the transaction).
  std::vector<GatherPiece> owned;
  /// A view of a caller's pieces with their summary (it must be that of exactly these pieces).
  void view(const GatherPiece* p, size_t n, const GatherSummary& s) {
    ptr_ = p;
    n_ = n;
    sum_ = s;
    summed_ = true;
    walk_ = nullptr;
  }
  /// The pieces' walk through a set-sampled cache (a view: valid during the transaction), or none.
  void set_walk(const SampledWalk* w) { walk_ = w; }
  const SampledWalk* walk() const { return walk_; }
  /// Back to `owned` (fill it after this call: its summary is taken at the first summary()).
  void own() {
    ptr_ = nullptr;
    summed_ = false;
    walk_ = nullptr;
  }
  const GatherPiece* data() const { return ptr_ ? ptr_ : owned.data(); }
  size_t size() const { return ptr_ ? n_ : owned.size(); }
  const GatherPiece* begin() const { return data(); }
  const GatherPiece* end() const { return data() + size(); }
  const GatherSummary& summary() const {
    if (!summed_) {
      sum_ = summarize(data(), size());
      summed_ = true;
    }
    return sum_;
  }
  tlm::tlm_extension_base* clone() const override {
    auto* e = new GatherExtension;
    e->owned.assign(begin(), end());
    return e;
  }
  void copy_from(const tlm::tlm_extension_base& other) override {
    const auto& o = static_cast<const GatherExtension&>(other);
    owned.assign(o.begin(), o.end());
    ptr_ = nullptr;
    summed_ = false;
    walk_ = nullptr;
  }

 private:
  const SampledWalk* walk_ = nullptr;
  const GatherPiece* ptr_ = nullptr;
  size_t n_ = 0;
  mutable GatherSummary sum_;
  mutable bool summed_ = false;
};

/// A read gather whose pieces begin with the pieces of the earlier gathers of the same stream
/// (`key`, valid for one `generation`), e.g. the subtiles of one tile reading prefixes of the
/// same tile list: a cache may replay the earlier walk's line placements instead of looking the
/// lines up again (an exact shortcut: a line that left its place is looked up as usual).
class WalkMemoExtension : public tlm::tlm_extension<WalkMemoExtension> {
 public:
  uint32_t key = 0;
  uint64_t generation = 0;
  tlm::tlm_extension_base* clone() const override {
    auto* e = new WalkMemoExtension;
    e->key = key;
    e->generation = generation;
    return e;
  }
  void copy_from(const tlm::tlm_extension_base& other) override {
    const auto& o = static_cast<const WalkMemoExtension&>(other);
    key = o.key;
    generation = o.generation;
  }
};

/// Marks a write whose pieces (GatherExtension) are atomic read-modify-write operations, one
/// per piece (e.g. the gradient adds of the atomic-add baseline). Caches in front of the L2 pass
/// it through; the L2 executes it on its atomic units (same-address operations serialise).
class AtomicExtension : public tlm::tlm_extension<AtomicExtension> {
 public:
  tlm::tlm_extension_base* clone() const override { return new AtomicExtension; }
  void copy_from(const tlm::tlm_extension_base&) override {}
};

template <class Ext>
inline const Ext* extension_of(const tlm::tlm_generic_payload& tx) {
  const Ext* e = nullptr;
  tx.get_extension(e);
  return e;
}

inline bool timing_only(const tlm::tlm_generic_payload& tx) {
  const TimingOnlyExtension* e = nullptr;
  tx.get_extension(e);
  return e != nullptr;
}

inline int initiator_of(const tlm::tlm_generic_payload& tx) {
  const InitiatorExtension* e = nullptr;
  tx.get_extension(e);
  return e ? e->id : kNoInitiator;
}

/// Fill a payload for a plain read or write of `len` bytes (no byte enables, no streaming).
inline void setup_payload(tlm::tlm_generic_payload& tx, tlm::tlm_command cmd, uint64_t addr, void* data,
                          unsigned len) {
  tx.set_command(cmd);
  tx.set_address(addr);
  tx.set_data_ptr(static_cast<unsigned char*>(data));
  tx.set_data_length(len);
  tx.set_streaming_width(len);
  tx.set_byte_enable_ptr(nullptr);
  tx.set_byte_enable_length(0);
  tx.set_dmi_allowed(false);
  tx.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
}

/// Thrown by initiators when a transaction comes back with an error response; the message
/// names the initiator, the command, the address and the response.
class BusError : public std::runtime_error {
 public:
  BusError(const std::string& who, const tlm::tlm_generic_payload& tx);
  uint64_t address;
  tlm::tlm_response_status status;
};

}  // namespace rtgs::platform

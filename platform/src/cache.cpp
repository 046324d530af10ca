// Timing-only set-associative write-back cache: tag walk per request, burst fills/write-backs.
#include "rtgs/platform/cache.hpp"

#include <algorithm>
#include <cstring>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include "rtgs/common/log.hpp"
#include "rtgs/common/radix_sort.hpp"

namespace rtgs::platform {

using sc_core::sc_time;
using tlm::tlm_response_status;

namespace {

uint64_t checked_sets(uint64_t size_bytes, unsigned line_bytes, unsigned ways) {
  if (line_bytes == 0 || ways == 0 || size_bytes == 0 || size_bytes % (uint64_t(line_bytes) * ways) != 0)
    throw std::invalid_argument("cache: size " + std::to_string(size_bytes) + " B is not a positive multiple of " +
                                std::to_string(line_bytes) + " B lines x " + std::to_string(ways) + " ways");
  return size_bytes / (uint64_t(line_bytes) * ways);
}

// Appends a run field by field: push_back({first, count}) builds the pair on the stack and
// reloads it with one 16-byte load from two 8-byte stores (a store-forwarding stall per miss).
template <class Run>
void push_run(std::vector<Run>& v, uint64_t first, uint64_t count) {
  auto& r = v.emplace_back();  // (inline; resize(size + 1) would call out per run)
  r.first = first;
  r.count = count;
}

sc_time cycles(double n, double freq_mhz) { return sc_time(n * 1000.0 / freq_mhz, sc_core::SC_NS); }

std::string status_text(tlm_response_status s) {
  tlm::tlm_generic_payload p;
  p.set_response_status(s);
  return p.get_response_string();
}

}  // namespace

Cache::Cache(sc_core::sc_module_name name, uint64_t size_bytes, unsigned line_bytes, unsigned ways,
             sc_time hit_latency, bool allow_dmi, sc_time line_interval)
    : sc_module(name),
      socket("socket"),
      mem("mem"),
      sets_(checked_sets(size_bytes, line_bytes, ways)),
      line_bytes_(line_bytes),
      ways_(ways),
      hit_latency_(hit_latency),
      line_interval_(line_interval),
      allow_dmi_(allow_dmi),
      tag_(size_t(sets_) * ways, kInvalid),
      lru_(size_t(sets_) * ways, 0),
      dirty_(size_t(sets_) * ways, 0),
      log_(rtgs::log::get(this->name())) {
  sets_magic_ = ~uint64_t(0) / sets_ + 1;
  if ((line_bytes_ & (line_bytes_ - 1)) == 0)
    while ((1u << line_shift_) < line_bytes_) ++line_shift_;
  else
    line_shift_ = -1;
  uint64_t hint_size = 1;
  while (hint_size < 2 * sets_ * ways) hint_size <<= 1;
  hint_.assign(size_t(hint_size), 0);
  hint_mask_ = hint_size - 1;
  socket.register_b_transport(this, &Cache::b_transport);
  socket.register_nb_transport_fw(this, &Cache::nb_transport_fw);
  socket.register_get_direct_mem_ptr(this, &Cache::get_direct_mem_ptr);
  socket.register_transport_dbg(this, &Cache::transport_dbg);
  mem.register_invalidate_direct_mem_ptr(this, &Cache::invalidate_direct_mem_ptr);
}

Cache::Cache(sc_core::sc_module_name name, const CacheParams& p)
    : Cache(name, p.size_bytes, p.line_bytes, p.ways, p.hit_latency, p.allow_dmi, p.line_interval) {
  set_port_params(p);
}

void Cache::set_port_params(const CacheParams& p) {
  if (p.ports > 0 && p.bytes_per_cycle == 0) throw std::invalid_argument("cache: bytes_per_cycle must be >= 1 with ports");
  port_free_.assign(p.ports, sc_time());
  bytes_per_cycle_ = std::max(1u, p.bytes_per_cycle);
  cycle_ = p.cycle;
  execute_atomics_ = p.execute_atomics;
  credit_replays_ = p.credit_replays;
  const unsigned k = std::max(1u, p.sample);
  if ((k & (k - 1)) != 0) throw std::invalid_argument("cache " + std::string(name()) + ": sample must be a power of two");
  if (k > 1 && (line_bytes_ > 128 || 128 % line_bytes_ != 0 || (sets_ * line_bytes_) % (uint64_t(k) * 128) != 0))
    throw std::invalid_argument("cache " + std::string(name()) + ": set sampling by " + std::to_string(k) +
                                " needs line_bytes <= 128 dividing 128 and sets x line_bytes (" +
                                std::to_string(sets_ * line_bytes_) + ") a multiple of " + std::to_string(k * 128));
  sample_ = k;
  sample_mask_ = k - 1;
  granule_shift_ = 0;
  while (k > 1 && (line_bytes_ << granule_shift_) < 128) ++granule_shift_;
  stats_.sample = k;
  sampling_ = LineSampling{};
  if (line_shift_ >= 0) sampling_ = LineSampling{line_bytes_, sample_, unsigned(line_shift_), granule_shift_};
  atomic_rmw_ = p.atomic_rmw;
  atomic_free_.assign(std::max(1u, p.atomic_units), 0);
  atomic_addr_.assign(4096, AtomicSlot{});
  atomic_used_ = 0;
}

Cache::~Cache() = default;

namespace {
CacheParams params_from(int size_kb, int line_bytes, int ways, int hit_cycles, const Config& cfg) {
  CacheParams p;
  p.cycle = cycles(1, cfg.clock.freq_mhz);
  p.sample = unsigned(cfg.sim.memory_sample);
  p.size_bytes = uint64_t(size_kb) * 1024;
  p.line_bytes = unsigned(line_bytes);
  p.ways = unsigned(ways);
  p.hit_latency = cycles(hit_cycles, cfg.clock.freq_mhz);
  p.line_interval = cycles(1, cfg.clock.freq_mhz);
  p.allow_dmi = cfg.sim.dmi;
  return p;
}
}  // namespace

CacheParams Cache::l2_params(const Config& cfg) {
  CacheParams p = params_from(cfg.l2.size_kb, cfg.l2.line_bytes, cfg.l2.ways, cfg.l2.hit_cycles, cfg);
  p.ports = unsigned(cfg.l2.ports);
  p.bytes_per_cycle = unsigned(cfg.l2.bytes_per_cycle);
  p.execute_atomics = true;
  p.atomic_units = unsigned(cfg.gmu.atomic_units);
  p.atomic_rmw = cycles(cfg.gmu.atomic_rmw_cycles, cfg.clock.freq_mhz);
  return p;
}

CacheParams Cache::gcache_params(const Config& cfg) {
  CacheParams p = params_from(cfg.gcache.size_kb, cfg.gcache.line_bytes, cfg.gcache.ways, cfg.gcache.hit_cycles, cfg);
  p.credit_replays = cfg.sim.gsc_model == "shared";
  p.ports = unsigned(cfg.gcache.ports);
  p.bytes_per_cycle = unsigned(cfg.gcache.bytes_per_cycle);
  return p;
}

// ---- tags -------------------------------------------------------------------------------

size_t Cache::find(uint64_t line) const {
  const size_t base = set_of(line) * ways_;
  if (const size_t h = base + hint_[size_t(line & hint_mask_)]; tag_[h] == line) return h;  // hints are < ways
  for (unsigned w = 0; w < ways_; ++w)
    if (tag_[base + w] == line) return base + w;
  return kNone;
}

bool Cache::lookup(uint64_t line, size_t set, size_t& slot) const {
  const size_t base = set * ways_;
  const uint64_t* tags = &tag_[base];
  if (const unsigned h = hint_[size_t(line & hint_mask_)]; tags[h] == line) {
    slot = base + h;
    return true;
  }
  for (unsigned w = 0; w < ways_; ++w)
    if (tags[w] == line) {
      slot = base + w;
      return true;
    }
  // Victim: empty ways have stamp 0 below every valid way's, so the first minimum is the first
  // empty way if there is one, else the least recently used.
  const uint64_t* lru = &lru_[base];
  unsigned v = 0;
  for (unsigned w = 1; w < ways_; ++w)
    if (lru[w] < lru[v]) v = w;
  slot = base + v;
  return false;
}

bool Cache::contains(uint64_t addr) const { return find(addr / line_bytes_) != kNone; }

bool Cache::is_dirty(uint64_t addr) const {
  const size_t i = find(addr / line_bytes_);
  return i != kNone && dirty_[i] != 0;
}

void Cache::invalidate() {
  std::fill(tag_.begin(), tag_.end(), kInvalid);
  std::fill(lru_.begin(), lru_.end(), 0);
  std::fill(dirty_.begin(), dirty_.end(), 0);
}

// ---- downstream helpers -----------------------------------------------------------------

const tlm::tlm_dmi* Cache::dmi_for(uint64_t addr, unsigned len, bool write) {
  const uint64_t last = addr + len - 1;
  auto covers = [&](const tlm::tlm_dmi& d) {
    return d.get_start_address() <= addr && last <= d.get_end_address() &&
           (write ? d.is_write_allowed() : d.is_read_allowed());
  };
  for (const tlm::tlm_dmi& d : dmi_regions_)
    if (covers(d)) return &d;
  for (const auto& r : dmi_refused_)
    if (r.first <= addr && last <= r.second) return nullptr;
  tlm::tlm_generic_payload p;
  setup_payload(p, write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND, addr, nullptr, len);
  tlm::tlm_dmi d;
  const bool granted = mem->get_direct_mem_ptr(p, d);
  if (granted) {
    if (dmi_regions_.size() >= 64) dmi_regions_.clear();
    dmi_regions_.push_back(d);
    if (covers(d)) return &dmi_regions_.back();
  }
  // Refused (remember the refused range) or granted without covering this access (remember
  // the access): later accesses there go straight to debug transport. Cleared on invalidation.
  if (dmi_refused_.size() >= 64) dmi_refused_.clear();
  if (!granted && d.get_start_address() <= addr && last <= d.get_end_address())
    dmi_refused_.emplace_back(d.get_start_address(), d.get_end_address());
  else
    dmi_refused_.emplace_back(addr, last);
  return nullptr;
}

Cache::Moved Cache::functional(tlm::tlm_command cmd, uint64_t addr, unsigned char* data, unsigned len,
                                bool check_only) {
  if (check_only) {
    // Only whether memory answers at [addr, addr + len): a DMI region that covers it, else a
    // debug read into scratch (never a write: the caller's data must not reach memory).
    if (dmi_for(addr, len, false) != nullptr) return Moved::kDmi;
    if (check_.size() < len) check_.resize(len);
    tlm::tlm_generic_payload p;
    setup_payload(p, tlm::TLM_READ_COMMAND, addr, check_.data(), len);
    return mem->transport_dbg(p) == len ? Moved::kDebug : Moved::kFailed;
  }
  const bool write = cmd == tlm::TLM_WRITE_COMMAND;
  if (const tlm::tlm_dmi* d = dmi_for(addr, len, write)) {
    unsigned char* p = d->get_dmi_ptr() + (addr - d->get_start_address());
    if (write) std::memcpy(p, data, len);
    else std::memcpy(data, p, len);
    return Moved::kDmi;
  }
  tlm::tlm_generic_payload p;
  setup_payload(p, cmd, addr, data, len);
  return mem->transport_dbg(p) == len ? Moved::kDebug : Moved::kFailed;
}

tlm_response_status Cache::burst(tlm::tlm_command cmd, uint64_t first_line, uint64_t lines, sc_time& delay,
                                 const InitiatorExtension* who) {
  Run r{first_line, lines};
  return bursts(cmd, &r, 1, delay, who);
}

tlm_response_status Cache::bursts(tlm::tlm_command cmd, const Run* runs, size_t n, sc_time& delay,
                                  const InitiatorExtension* who) {
  // The cache holds tags only: a fill brings nothing this model keeps and a write-back carries
  // what memory already holds (the request data went down functionally). So the transfer is
  // timing-only (its buffer is scratch, not data); a write-back still checks that memory
  // answers there. Several runs go down as one gather (one transaction, every run's lines).
  if (n == 0) return tlm::TLM_OK_RESPONSE;
  uint64_t lo = runs[0].first, hi = runs[0].first + runs[0].count;
  uint64_t total = 0;
  for (size_t i = 0; i < n; ++i) {
    lo = std::min(lo, runs[i].first);
    hi = std::max(hi, runs[i].first + runs[i].count);
    total += runs[i].count;
  }
  if (cmd == tlm::TLM_WRITE_COMMAND) {
    // Memory answers for every run if a DMI region already held covers them all; else run by run.
    const uint64_t a0 = lo * line_bytes_, a1 = hi * line_bytes_ - 1;
    const bool covered = std::any_of(dmi_regions_.begin(), dmi_regions_.end(), [&](const tlm::tlm_dmi& d) {
      return d.get_start_address() <= a0 && a1 <= d.get_end_address() && d.is_read_allowed();
    });
    for (size_t i = 0; i < n && !covered; ++i) {
      const auto bytes = unsigned(runs[i].count * line_bytes_);
      if (scratch_.size() < bytes) scratch_.resize(bytes);
      if (functional(tlm::TLM_READ_COMMAND, runs[i].first * line_bytes_, scratch_.data(), bytes, true) == Moved::kFailed)
        return tlm::TLM_ADDRESS_ERROR_RESPONSE;
    }
  }
  const uint64_t addr = lo * line_bytes_;
  const auto extent = unsigned((hi - lo) * line_bytes_);
  if (scratch_.size() < line_bytes_) scratch_.resize(line_bytes_);
  tlm::tlm_generic_payload& p = down_tx_;
  setup_payload(p, cmd, addr, scratch_.data(), extent);  // timing-only: the buffer is never read
  InitiatorExtension ext;
  if (who != nullptr) {
    ext.copy_from(*who);
    p.set_extension(&ext);
  }
  TimingOnlyExtension timing;
  timing.weight = sample_;
  p.set_extension(&timing);
  if (n > 1) {
    down_gather_.own();
    down_gather_.owned.clear();
    for (size_t i = 0; i < n; ++i)
      push_piece(down_gather_.owned, (runs[i].first - lo) * line_bytes_, unsigned(runs[i].count * line_bytes_));
    p.set_extension(&down_gather_);
  }
  mem->b_transport(p, delay);
  if (n > 1) p.clear_extension(&down_gather_);
  p.clear_extension(&timing);
  if (who != nullptr) p.clear_extension(&ext);
  if (cmd == tlm::TLM_READ_COMMAND) {
    stats_.fill_bursts += n;
    stats_.fill_bytes += total * line_bytes_ * sample_;
  } else {
    stats_.writeback_bursts += n;
    stats_.writeback_bytes += total * line_bytes_ * sample_;
  }
  return p.get_response_status();
}

tlm_response_status Cache::write_back_runs(std::vector<uint64_t>& victims, const sc_time& issue,
                                           const InitiatorExtension* who, sc_time& done) {
  done = issue;
  if (victims.empty()) return tlm::TLM_OK_RESPONSE;
  if (!std::is_sorted(victims.begin(), victims.end())) radix_sort(victims, sort_scratch_);
  runs_.clear();
  for (size_t i = 0; i < victims.size();) {
    size_t j = i + 1;
    while (j < victims.size() && victims[j] == victims[j - 1] + 1) ++j;
    push_run(runs_, victims[i], j - i);
    i = j;
  }
  sc_time d = issue;
  const tlm_response_status s = bursts(tlm::TLM_WRITE_COMMAND, runs_.data(), runs_.size(), d, who);
  if (s != tlm::TLM_OK_RESPONSE) {
    log_->warn("write-back of {} lines from 0x{:x} failed: {}", victims.size(), victims[0] * line_bytes_, status_text(s));
    return s;
  }
  done = std::max(done, d);
  return tlm::TLM_OK_RESPONSE;
}

// ---- line walks -------------------------------------------------------------------------

void Cache::walk_lines(uint64_t first, uint64_t last, bool write, uint64_t addr, unsigned len, WalkCounts& c) {
  const GatherPiece one{0, len};
  walk_pieces(&one, 1, addr, write, c, first, last);
}

void Cache::walk_pieces(const GatherPiece* pieces, size_t n, uint64_t base_addr, bool write, WalkCounts& c,
                        uint64_t first0, uint64_t last0, Memo* record) {
  // The hit path with the arrays, counters and the LRU stamp in locals: stores through the
  // members (and through uint8_t, which aliases everything) would reload them every line.
  uint64_t* __restrict tag = tag_.data();
  uint64_t* __restrict lru = lru_.data();
  uint8_t* __restrict dirty = dirty_.data();
  const uint8_t* __restrict hint = hint_.data();
  const uint64_t mask = hint_mask_, sets = sets_;
  const unsigned ways = ways_;
  uint64_t hits = 0, stamp = stamp_;
  // (a memo's total_end continues the replayed prefix's count: its base is that prefix's lines)
  const uint64_t lines0 = c.lines - (record != nullptr && !record->total_end.empty() ? record->total_end.back() : 0);
  for (size_t i = 0; i < n; ++i) {
    const uint64_t addr = base_addr + pieces[i].offset;
    const unsigned len = pieces[i].len;
    const uint64_t first = n == 1 && first0 != kNoLine ? first0 : line_of(addr);
    const uint64_t last = n == 1 && last0 != kNoLine ? last0 : line_of(addr + len - 1);
    c.lines += last - first + 1;
    if (sample_mask_ != 0) {  // set sampling: a piece inside one unsampled granule is skipped whole
      const uint64_t g0 = first >> granule_shift_, g1 = last >> granule_shift_;
      if (g0 == g1 && (g0 & sample_mask_) != 0) {
        if (record != nullptr) {
          record->piece_end.push_back(uint32_t(record->line.size()));
          record->total_end.push_back(c.lines - lines0);
        }
        continue;
      }
    }
    // With set sampling, only the lines of sampled granules: from one to the next (g + k).
    // (a granule holds 2^gshift lines: a power of two, checked at construction)
    const unsigned gshift = sample_mask_ != 0 ? granule_shift_ : 0;
    const uint64_t jump = sample_mask_ != 0 ? (uint64_t(sample_mask_) + 1) << gshift : 1;
    uint64_t l = first;
    if (sample_mask_ != 0) {
      const uint64_t g = first >> gshift;
      const uint64_t gs = (g + sample_mask_) & ~uint64_t(sample_mask_);  // first sampled granule >= g
      if (gs != g) l = gs << gshift;
    }
    for (; l <= last;) {
      const uint64_t run_end = std::min(last, sample_mask_ != 0 ? (((l >> gshift) + 1) << gshift) - 1 : last);
      size_t set = set_of(l);
      for (; l <= run_end; ++l, set = set + 1 == sets ? 0 : set + 1) {
      const size_t base = set * ways;
      size_t slot = base + hint[size_t(l & mask)];  // the predicted way first (hints are < ways)
      if (record != nullptr) {
        record->line.push_back(l);
      }
      if (tag[slot] != l) {  // (resolve() spelt out: calling it here added 8 % to this loop's instructions, callgrind)
        const bool hit = lookup(l, set, slot);
        set_hint(l, slot, base);
        if (!hit) {
          stamp_ = stamp;
          miss(l, slot, write, addr, len, c);
          stamp = stamp_;
          if (record != nullptr) record->slot.push_back(uint32_t(slot));
          continue;
        }
      }
      if (record != nullptr) record->slot.push_back(uint32_t(slot));
      lru[slot] = ++stamp;
      if (write) dirty[slot] = 1;
      ++hits;
      }
      if (jump > 1) l = ((run_end >> gshift) << gshift) + jump;  // the next sampled granule
    }
    if (record != nullptr) {
      record->piece_end.push_back(uint32_t(record->line.size()));
      record->total_end.push_back(c.lines - lines0);
    }
  }
  stamp_ = stamp;
  c.hits += hits;
}

bool Cache::resolve(uint64_t l, size_t set, size_t& slot, bool write, uint64_t addr, unsigned len, uint64_t& stamp,
                    WalkCounts& c) {
  const bool hit = lookup(l, set, slot);
  set_hint(l, slot, set * ways_);
  if (!hit) {
    stamp_ = stamp;
    miss(l, slot, write, addr, len, c);
    stamp = stamp_;
  }
  return hit;
}

void Cache::walk_sampled(const SampledWalk& w, WalkCounts& c) {
  // walk_pieces' per-line path over the lines it would walk (reads: no dirty bits).
  uint64_t* __restrict tag = tag_.data();
  uint64_t* __restrict lru = lru_.data();
  const uint8_t* __restrict hint = hint_.data();
  const uint64_t mask = hint_mask_;
  const unsigned ways = ways_;
  uint64_t hits = 0, stamp = stamp_;
  for (size_t i = 0; i < w.n; ++i) {
    const uint64_t l = w.lines[i];
    const size_t set = set_of(l), base = set * ways;
    size_t slot = base + hint[size_t(l & mask)];
    if (tag[slot] != l && !resolve(l, set, slot, false, l * line_bytes_, line_bytes_, stamp, c)) continue;
    lru[slot] = ++stamp;
    ++hits;
  }
  stamp_ = stamp;
  c.hits += hits + w.repeats;
  c.lines += w.all_lines;
}

void Cache::walk_memo(const WalkMemoExtension& mx, const GatherPiece* pieces, size_t n, uint64_t base_addr,
                      WalkCounts& c) {
  if (memos_.size() <= mx.key) memos_.resize(size_t(mx.key) + 1);
  Memo& m = memos_[mx.key];
  if (m.generation != mx.generation) {
    m.generation = mx.generation;
    m.line.clear();
    m.slot.clear();
    m.piece_end.clear();
    m.total_end.clear();
  }
  // Replay the lines of the pieces walked before: a line still in its slot is a hit there
  // (a line is in at most one slot); otherwise it is looked up as the walk would.
  const size_t replay = std::min(n, m.piece_end.size());
  const size_t lines = replay ? m.piece_end[replay - 1] : 0;
  stats_.memo_lines += lines;
  c.lines += replay ? m.total_end[replay - 1] : 0;
  if (credit_replays_) {  // sim.gsc_model = shared: resident by assumption
    c.hits += lines;
    stamp_ += lines;
    if (replay < n) walk_pieces(pieces + replay, n - replay, base_addr, false, c, kNoLine, kNoLine, &m);
    return;
  }
  uint64_t* __restrict tag = tag_.data();
  uint64_t* __restrict lru = lru_.data();
  uint64_t hits = 0, stamp = stamp_;
  for (size_t i = 0; i < lines; ++i) {
    const uint64_t l = m.line[i];
    size_t slot = m.slot[i];
    if (tag[slot] != l) {
      const bool hit = resolve(l, set_of(l), slot, false, l * line_bytes_, line_bytes_, stamp, c);
      m.slot[i] = uint32_t(slot);
      if (!hit) continue;
    }
    lru[slot] = ++stamp;
    ++hits;
  }
  stamp_ = stamp;
  c.hits += hits;
  if (replay < n) walk_pieces(pieces + replay, n - replay, base_addr, false, c, kNoLine, kNoLine, &m);
}

void Cache::miss(uint64_t l, size_t slot, bool write, uint64_t addr, unsigned len, WalkCounts& c) {
  ++c.misses;
  if (tag_[slot] != kInvalid) {
    ++c.evictions;
    if (dirty_[slot]) victims_.push_back(tag_[slot]);
  }
  const uint64_t lo = l * line_bytes_;
  const bool full_write = write && addr <= lo && addr + len >= lo + line_bytes_;
  tag_[slot] = l;
  lru_[slot] = ++stamp_;
  dirty_[slot] = uint8_t(write);
  allocated_.push_back(l);
  if (!full_write) {
    if (!fills_.empty() && fills_.back().first + fills_.back().count == l) ++fills_.back().count;
    else push_run(fills_, l, 1);
  }
}

// A request of n >= sets * ways lines touches each of its lines once and every set at least
// `ways` times. So (LRU) each set ends holding its last `ways` lines of the request, and only a
// line resident before the request can hit. Per set, the lines are walked one by one only while
// such a line is still in the set (their stamps are older than any line of the request, so each
// miss evicts one of them: at most `ways` misses plus the hits); every later line of that set
// misses and the evictions follow access order. Stamps are those the per-line walk gives
// (stamp_ + 1 + offset in the request), so later requests see the same LRU order.
void Cache::walk_streaming(uint64_t first, uint64_t last, bool write, uint64_t addr, unsigned len, WalkCounts& c) {
  const uint64_t S = sets_;
  const uint64_t stamp0 = stamp_;
  hit_bits_.assign(size_t((last - first) / 64 + 1), 0);  // the request's lines that hit, by offset
  // A write request dirties all its lines: those it evicts again are written back as one range
  // [first, last - S * ways] (merged below); victims_ collects the other dirty evictions.
  for (uint64_t s = 0; s < S; ++s) {
    const uint64_t x0 = first + (s + S - first % S) % S;  // first line of the request in set s
    const uint64_t k = (last - x0) / S + 1;              // its lines in set s (>= ways)
    const size_t base = size_t(s) * ways_;
    uint64_t older = 0;  // ways holding a line from before the request
    bool can_hit = false;  // one of them is a line of the request
    for (unsigned w = 0; w < ways_; ++w)
      if (const uint64_t t = tag_[base + w]; t != kInvalid) {
        older |= uint64_t(1) << w;
        can_hit |= t >= first && t <= last;
      }
    // Without a possible hit every line of the set misses and the evictions follow the stamps
    // (empty ways first, then by age): the bulk path below does exactly that.
    if (!can_hit) older = 0;
    uint64_t j = 0;
    for (; j < k && older != 0; ++j) {
      const uint64_t l = x0 + j * S;
      size_t slot = 0;
      const bool hit = lookup(l, size_t(s), slot);
      set_hint(l, slot, base);
      older &= ~(uint64_t(1) << (slot - base));
      lru_[slot] = stamp0 + (l - first) + 1;
      if (hit) {
        dirty_[slot] |= uint8_t(write);
        ++c.hits;
        hit_bits_[size_t((l - first) >> 6)] |= uint64_t(1) << ((l - first) & 63);
        continue;
      }
      ++c.misses;
      if (tag_[slot] != kInvalid) {  // a line from before the request
        ++c.evictions;
        if (dirty_[slot]) victims_.push_back(tag_[slot]);
      }
      tag_[slot] = l;
      dirty_[slot] = uint8_t(write);
      allocated_.push_back(l);
    }
    const uint64_t r = k - j;  // the set's remaining lines: all misses
    if (r == 0) continue;
    c.misses += r;
    // Eviction order: empty ways (first first), then the resident lines by age, then the
    // remaining lines themselves in access order.
    order_.resize(ways_);
    for (unsigned w = 0; w < ways_; ++w) {  // insertion sort by stamp (stable; a set's few ways)
      size_t i = w;
      for (; i > 0 && lru_[order_[i - 1]] > lru_[base + w]; --i) order_[i] = order_[i - 1];
      order_[i] = base + w;
    }
    const uint64_t evict_resident = std::min<uint64_t>(r, ways_);
    for (uint64_t i = 0; i < evict_resident; ++i) {
      const size_t slot = order_[size_t(i)];
      if (tag_[slot] == kInvalid) continue;
      ++c.evictions;
      const uint64_t t = tag_[slot];
      // resident lines are the request's own by now; a write's are in the range
      if (dirty_[slot] && !(write && t >= first && t <= last)) victims_.push_back(t);
    }
    if (r > ways_) c.evictions += r - ways_;  // remaining lines evicted by later ones (dirty iff write: the range)
    // Final contents: the last min(r, ways) remaining lines replace the oldest ways.
    const uint64_t keep = std::min<uint64_t>(r, ways_);
    for (uint64_t i = 0; i < keep; ++i) {
      const uint64_t l = x0 + (k - keep + i) * S;
      const size_t slot = order_[size_t(i)];
      set_hint(l, slot, base);
      tag_[slot] = l;
      lru_[slot] = stamp0 + (l - first) + 1;
      dirty_[slot] = uint8_t(write);
      allocated_.push_back(l);
    }
  }
  stamp_ = stamp0 + (last - first + 1);
  if (write && last >= first + S * ways_) {
    const uint64_t hi = last - S * ways_;  // [first, hi]: the request's lines not resident at the end
    radix_sort(victims_, sort_scratch_);
    merged_.clear();
    merged_.reserve(victims_.size() + size_t(hi - first + 1));
    size_t v = 0;
    for (uint64_t l = first; l <= hi; ++l) {
      while (v < victims_.size() && victims_[v] <= l) merged_.push_back(victims_[v++]);
      merged_.push_back(l);
    }
    while (v < victims_.size()) merged_.push_back(victims_[v++]);
    victims_.swap(merged_);
  }
  // Fills: the missing lines that need data, in address order, as runs (a write fills only a
  // partial first or last line).
  auto needs_fill = [&](uint64_t l) {
    const uint64_t lo = l * line_bytes_;
    return !(write && addr <= lo && addr + len >= lo + line_bytes_);
  };
  auto add_run = [&](uint64_t a, uint64_t b) {  // missing lines [a, b]
    if (a > b) return;
    if (write) {  // only a partial first or last line of the request can need a fill
      const uint64_t ends[2] = {a, b};
      for (int e = 0; e < (a == b ? 1 : 2); ++e) {
        const uint64_t l = ends[e];
        if (!needs_fill(l)) continue;
        if (!fills_.empty() && fills_.back().first + fills_.back().count == l) ++fills_.back().count;
        else push_run(fills_, l, 1);
      }
      return;
    }
    push_run(fills_, a, b - a + 1);
  };
  uint64_t next = first;
  for (size_t w = 0; c.hits != 0 && w < hit_bits_.size(); ++w)  // (c counts this request only)
    for (uint64_t bits = hit_bits_[w]; bits; bits &= bits - 1) {  // the hits in address order
      const uint64_t h = first + w * 64 + uint64_t(__builtin_ctzll(bits));
      if (h > next) add_run(next, h - 1);
      next = h + 1;
    }
  add_run(next, last);
}

// ---- upstream interface -----------------------------------------------------------------

sc_time Cache::take_port(const sc_time& t, uint64_t lines) {
  if (port_free_.empty()) return t;
  if (external_ports_) {  // the caller holds a port: only its occupancy
    const uint64_t beats = (lines * line_bytes_ + bytes_per_cycle_ - 1) / bytes_per_cycle_;
    last_occupancy_ = sc_time::from_value(cycle_.value() * beats);
    stats_.port_busy += last_occupancy_;
    return t;
  }
  const sc_time now = sc_core::sc_time_stamp();
  const sc_time arrival = now + t;
  size_t p = 0;
  for (size_t i = 1; i < port_free_.size(); ++i)
    if (port_free_[i] < port_free_[p]) p = i;
  const sc_time start = std::max(arrival, port_free_[p]);
  const uint64_t beats = (lines * line_bytes_ + bytes_per_cycle_ - 1) / bytes_per_cycle_;
  const sc_time occ = sc_time::from_value(cycle_.value() * beats);
  port_free_[p] = start + occ;
  stats_.port_wait += start - arrival;
  stats_.port_busy += occ;
  return start - now;
}

Cache::AtomicSlot& Cache::atomic_slot(uint64_t a, uint64_t now) {
  if (2 * (atomic_used_ + 1) > atomic_addr_.size()) atomic_rebuild(now);
  const size_t mask = atomic_addr_.size() - 1;
  size_t i = size_t((a * 0x9E3779B97F4A7C15ull) >> 20) & mask;
  AtomicSlot* reuse = nullptr;  // the first slot on the chain whose RMW has ended
  for (;; i = (i + 1) & mask) {
    AtomicSlot& s = atomic_addr_[i];
    if (!s.used) break;
    if (s.addr == a) return s;
    if (reuse == nullptr && s.end <= now) reuse = &s;
  }
  AtomicSlot& s = reuse != nullptr ? *reuse : atomic_addr_[i];
  if (!s.used) ++atomic_used_;
  s.used = true;
  s.addr = a;
  s.end = 0;
  return s;
}

void Cache::atomic_rebuild(uint64_t now) {
  // Keep the entries still in flight; at most a quarter of the new table is live.
  std::vector<AtomicSlot> live;
  for (const AtomicSlot& s : atomic_addr_)
    if (s.used && s.end > now) live.push_back(s);
  size_t cap = 4096;
  while (cap < 4 * (live.size() + 1)) cap *= 2;
  atomic_addr_.assign(cap, AtomicSlot{});
  atomic_used_ = 0;
  for (const AtomicSlot& s : live) {
    const size_t mask = cap - 1;
    size_t i = size_t((s.addr * 0x9E3779B97F4A7C15ull) >> 20) & mask;
    while (atomic_addr_[i].used) i = (i + 1) & mask;
    atomic_addr_[i] = s;
    ++atomic_used_;
  }
}

sc_time Cache::execute_atomic(const GatherExtension& g, uint64_t base, const sc_time& ready) {
  // ready: offset to now at which the RMWs may start (hit path and fills done). Times are
  // sc_time values (the time resolution).
  const uint64_t now = sc_core::sc_time_stamp().value();
  const uint64_t t0 = now + ready.value(), rmw = atomic_rmw_.value();
  uint64_t last = t0, wait = 0;
  // The units are alike: a min-heap of their free times gives the earliest-free one.
  auto& heap = atomic_free_;
  const auto later = std::greater<uint64_t>();
  for (const GatherPiece& pc : g) {
    std::pop_heap(heap.begin(), heap.end(), later);
    AtomicSlot& slot = atomic_slot(base + pc.offset, now);
    uint64_t start = std::max(t0, heap.back());
    if (slot.end > start) {  // an RMW to this address is still in flight
      start = slot.end;
      ++stats_.atomic_conflicts;
    }
    wait += start - t0;
    const uint64_t end = start + rmw;
    heap.back() = end;
    std::push_heap(heap.begin(), heap.end(), later);
    slot.end = end;
    last = std::max(last, end);
    ++stats_.atomic_ops;
  }
  stats_.atomic_wait += sc_time::from_value(wait);
  return sc_time::from_value(last - now);
}

void Cache::b_transport(int, tlm::tlm_generic_payload& tx, sc_time& delay) {
  last_occupancy_ = sc_time();
  const unsigned len = tx.get_data_length();
  const GatherExtension* gather = extension_of<GatherExtension>(tx);
  const bool atomic = extension_of<AtomicExtension>(tx) != nullptr;
  if ((!tx.is_read() && !tx.is_write()) || tx.get_byte_enable_ptr() != nullptr || tx.get_streaming_width() < len ||
      len == 0 || (atomic && (!execute_atomics_ || gather == nullptr))) {
    ++(atomic ? stats_.atomics_forwarded : stats_.bypass);
    mem->b_transport(tx, delay);
    if (tx.is_response_error()) ++stats_.errors;
    return;
  }
  const bool write = tx.is_write() || atomic;
  const uint64_t addr = tx.get_address();
  const InitiatorExtension* who = nullptr;
  tx.get_extension(who);
  InitiatorStats& st = stats_.per_initiator[Stats::slot(who != nullptr ? who->id : kNoInitiator)];
  uint64_t req_bytes = len;  // what the request moves: a gather its pieces, a sampled fill its weight
  if (gather != nullptr) {
    const GatherSummary& sum = gather->summary();
    if (sum.empty_piece || sum.extent > len) {
      ++stats_.errors;
      tx.set_response_status(tlm::TLM_GENERIC_ERROR_RESPONSE);  // an empty piece or one outside the payload
      return;
    }
    req_bytes = sum.bytes;
  }
  req_bytes *= weight_of(tx);

  // Walk the lines: hits update LRU (and dirty), misses allocate and collect fills/victims.
  fills_.clear();
  victims_.clear();
  allocated_.clear();
  WalkCounts wc;
  uint64_t n_lines = 0;
  if (gather != nullptr) {
    ++stats_.gathers;
    stats_.gather_pieces += gather->size();
    const WalkMemoExtension* memo = write ? nullptr : extension_of<WalkMemoExtension>(tx);
    const SampledWalk* sw = gather->walk();
    if (memo != nullptr) walk_memo(*memo, gather->data(), gather->size(), addr, wc);
    else if (sw != nullptr && !write && sw->base == addr && sw->sampling.line_bytes != 0 && sw->sampling == sampling_)
      walk_sampled(*sw, wc), ++stats_.sampled_walks;
    else walk_pieces(gather->data(), gather->size(), addr, write, wc);
    n_lines = wc.lines;
  } else {
    const uint64_t first = line_of(addr);
    const uint64_t last = line_of(addr + len - 1);
    n_lines = last - first + 1;
    // (the streaming walk visits every set: not with set sampling, whose per-line walk skips
    // the unsampled lines)
    if (streaming_walk_ && sample_ == 1 && ways_ <= 64 && n_lines >= sets_ * ways_)
      walk_streaming(first, last, write, addr, len, wc);
    else walk_lines(first, last, write, addr, len, wc);
  }
  const uint64_t hits = wc.hits, misses = wc.misses, evictions = wc.evictions;

  // Timing: port arbitration, pipelined hit path, one burst per missing run, write-backs
  // behind the fills. A sampled cache's fill or write-back names only the sampled lines and
  // stands for weight x as many: they occupy the port, its own lines make its latency.
  const sc_time issue = take_port(delay, n_lines * weight_of(tx)) + hit_latency_;
  sc_time done = issue + sc_time::from_value(line_interval_.value() * (n_lines - 1));
  tlm_response_status status = tlm::TLM_OK_RESPONSE;
  if (!fills_.empty()) {
    sc_time d = issue;
    status = bursts(tlm::TLM_READ_COMMAND, fills_.data(), fills_.size(), d, who);
    if (status == tlm::TLM_OK_RESPONSE) done = std::max(done, d);
  }
  const uint64_t n_writebacks = victims_.size();
  if (!victims_.empty()) {
    sc_time wb_done;
    const tlm_response_status s = write_back_runs(victims_, issue, who, wb_done);
    if (status == tlm::TLM_OK_RESPONSE) status = s;
  }

  if (atomic && status == tlm::TLM_OK_RESPONSE) done = std::max(done, execute_atomic(*gather, addr, done));

  // Functional data movement of the request itself (gathers and atomics are timing-only).
  Moved moved = Moved::kFailed;
  if (status == tlm::TLM_OK_RESPONSE) {
    moved = functional(tx.get_command(), addr, tx.get_data_ptr(), len, timing_only(tx) || gather != nullptr);
    if (moved == Moved::kFailed) status = tlm::TLM_ADDRESS_ERROR_RESPONSE;
    else ++(moved == Moved::kDmi ? stats_.functional_dmi : stats_.functional_dbg);
  }

  for (InitiatorStats* s : {&st, &stats_.total}) {
    ++s->accesses;
    s->line_hits += hits;
    s->line_misses += misses;
    s->evictions += evictions;
    s->writebacks += n_writebacks;
    if (status == tlm::TLM_OK_RESPONSE) (write ? s->bytes_written : s->bytes_read) += req_bytes;
  }
  delay = done;
  if (status != tlm::TLM_OK_RESPONSE) {
    for (uint64_t l : allocated_)
      if (const size_t i = find(l); i != kNone) clear_way(i);
    ++stats_.errors;
    log_->debug("{} of {} bytes at 0x{:x} failed downstream: {}", write ? "write" : "read", len, addr,
                status_text(status));
    tx.set_response_status(status);
    return;
  }
  tx.set_dmi_allowed(allow_dmi_ && moved == Moved::kDmi);
  tx.set_response_status(tlm::TLM_OK_RESPONSE);
}

tlm::tlm_sync_enum Cache::nb_transport_fw(int id, tlm::tlm_generic_payload& tx, tlm::tlm_phase& phase,
                                          sc_time& delay) {
  if (phase != tlm::BEGIN_REQ) return tlm::TLM_COMPLETED;
  Cache::b_transport(id, tx, delay);
  phase = tlm::BEGIN_RESP;
  return tlm::TLM_COMPLETED;
}

tlm_response_status Cache::flush(sc_time& delay) {
  victims_.clear();
  for (size_t i = 0; i < tag_.size(); ++i)
    if (tag_[i] != kInvalid && dirty_[i]) {
      victims_.push_back(tag_[i]);
      dirty_[i] = 0;
    }
  if (victims_.empty()) return tlm::TLM_OK_RESPONSE;
  const uint64_t n = victims_.size();
  stats_.total.writebacks += n;
  stats_.per_initiator[kInitCount].writebacks += n;
  sc_time done;
  const tlm_response_status s = write_back_runs(victims_, delay, nullptr, done);
  delay = std::max(delay, done);
  if (s != tlm::TLM_OK_RESPONSE) ++stats_.errors;
  return s;
}

bool Cache::get_direct_mem_ptr(int, tlm::tlm_generic_payload& tx, tlm::tlm_dmi& dmi) {
  if (!allow_dmi_) {
    ++stats_.dmi_refusals;
    dmi.set_start_address(0);
    dmi.set_end_address(std::numeric_limits<sc_dt::uint64>::max());
    dmi.set_granted_access(tlm::tlm_dmi::DMI_ACCESS_NONE);
    return false;
  }
  const bool ok = mem->get_direct_mem_ptr(tx, dmi);
  if (ok) {
    ++stats_.dmi_grants;
    dmi_forwarded_ = true;
  } else {
    ++stats_.dmi_refusals;
  }
  return ok;
}

unsigned Cache::transport_dbg(int, tlm::tlm_generic_payload& tx) { return mem->transport_dbg(tx); }

void Cache::invalidate_direct_mem_ptr(sc_dt::uint64 start, sc_dt::uint64 end) {
  dmi_regions_.erase(std::remove_if(dmi_regions_.begin(), dmi_regions_.end(),
                                    [&](const tlm::tlm_dmi& d) {
                                      return d.get_start_address() <= end && start <= d.get_end_address();
                                    }),
                     dmi_regions_.end());
  dmi_refused_.clear();
  if (dmi_forwarded_)
    for (unsigned i = 0; i < socket.size(); ++i) socket[int(i)]->invalidate_direct_mem_ptr(start, end);
}

void Cache::set_allow_dmi(bool allow) {
  allow_dmi_ = allow;
  if (!allow && dmi_forwarded_) {
    dmi_forwarded_ = false;
    for (unsigned i = 0; i < socket.size(); ++i)
      socket[int(i)]->invalidate_direct_mem_ptr(0, std::numeric_limits<sc_dt::uint64>::max());
  }
}

}  // namespace rtgs::platform

// Shared-memory flag buffers Input_done, gradient_ready, pruning_done (layout generated
// from memory_map.yaml): write a flag, or poll for the handshake (seq, iteration) with a
// simulated timeout. Flags with another sequence number or an older iteration are stale and
// ignored (counted), so no handshake can be mistaken for a previous one.
#pragma once

#include <algorithm>
#include <cstdint>

#include <systemc>

#include "rtgs/platform/bus_master.hpp"
#include "rtgs/platform/timeline.hpp"
#include "rtgs/rtgs_blocks.h"
#include "rtgs/rtgs_regs.h"

namespace rtgs::platform {

struct Flag {
  uint32_t seq = 0, frame = 0, iter = 0, value = 0;
};
static_assert(sizeof(Flag) == RTGS_FLAG_SIZE && offsetof(Flag, seq) == RTGS_FLAG_OFF_SEQ &&
                  offsetof(Flag, frame) == RTGS_FLAG_OFF_FRAME_ID && offsetof(Flag, iter) == RTGS_FLAG_OFF_ITERATION &&
                  offsetof(Flag, value) == RTGS_FLAG_OFF_VALUE,
              "Flag differs from blocks.yaml");

enum class FlagWait { Ok, Timeout, WrongFrame };

struct FlagPoll {
  FlagWait result = FlagWait::Timeout;
  Flag flag;             // the last flag read
  uint64_t stale = 0;    // polls that saw a stale flag
  uint64_t polls = 0;
};

/// The flag at `offset` of the flag block by its protocol name ("flag" for another offset).
inline const char* flag_name(uint32_t offset) {
  return offset == RTGS_FLAG_INPUT_DONE       ? "Input_done"
         : offset == RTGS_FLAG_GRADIENT_READY ? "gradient_ready"
         : offset == RTGS_FLAG_PRUNING_DONE   ? "pruning_done"
                                              : "flag";
}

inline void write_flag(BusMaster& bus, uint64_t flags_base, uint32_t offset, const Flag& f) {
  uint32_t w[4] = {f.seq, f.frame, f.iter, f.value};
  if (const FlagFault* x = bus.flag_fault; x && x->on && x->offset == offset && x->frame == f.frame) ++w[1];
  // Payload first, sequence number last: a reader never sees a new seq with old contents.
  bus.write(flags_base + offset + 4, &w[1], 12);
  bus.write(flags_base + offset, &w[0], 4);
  if (Timeline* tl = timeline_recording()) {
    static TrackRef track("shared memory", "flag buffers", 0);
    tl->instant(track.id(*tl), flag_name(offset), bus.now(), f.iter);
  }
}

inline Flag read_flag(BusMaster& bus, uint64_t flags_base, uint32_t offset) {
  uint32_t w[4];
  bus.read(flags_base + offset, w, 16);
  return Flag{w[0], w[1], w[2], w[3]};
}

/// Poll until the flag carries (seq, iter). A flag with the right seq and iter but another
/// frame id is a protocol error (WrongFrame). Gives up after `timeout` of simulated time.
/// Polls `interval` apart; a poll that sees the flag unchanged doubles the interval up to
/// `max_interval`, a change goes back to `interval` (max_interval <= interval: fixed).
inline FlagPoll poll_flag(BusMaster& bus, uint64_t flags_base, uint32_t offset, uint32_t seq, uint32_t frame,
                          uint32_t iter, const sc_core::sc_time& timeout, const sc_core::sc_time& interval,
                          const sc_core::sc_time& max_interval = sc_core::SC_ZERO_TIME) {
  FlagPoll p;
  const sc_core::sc_time deadline = bus.now() + timeout;
  sc_core::sc_time step = interval;
  Flag last;
  for (;;) {
    p.flag = read_flag(bus, flags_base, offset);
    if (p.flag.seq == seq && p.flag.iter == iter) {
      p.result = p.flag.frame == frame ? FlagWait::Ok : FlagWait::WrongFrame;
      ++p.polls;
      return p;
    }
    // A flag written during this wait that is not the awaited handshake is stale.
    const bool changed = p.flag.seq != last.seq || p.flag.iter != last.iter || p.flag.frame != last.frame;
    if (p.polls > 0 && changed) ++p.stale;
    if (p.polls > 0) step = changed ? interval : std::min(step + step, std::max(interval, max_interval));
    last = p.flag;
    ++p.polls;
    if (bus.now() >= deadline) {
      p.result = FlagWait::Timeout;
      return p;
    }
    bus.advance(std::min(step, deadline - bus.now()));
    bus.sync();  // let the other side run
  }
}

}  // namespace rtgs::platform

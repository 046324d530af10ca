// Bounded FIFO between two RTGS units (the hand-off channel of the unit graph): a full FIFO
// suspends its writer and an empty one its reader, in simulated time; the time each side
// spends blocked is counted (stall / idle) and the level is a plain variable the VCD tracer
// samples. Capacity is in weight units (an item may weigh more than one; every queue of the
// unit graph writes weight 1). Several writers may share a FIFO; several
// FIFOs may share their reader's wake-up event (a unit with many inputs waits on one event).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>
#include <utility>

#include <systemc>

#include "rtgs/platform/sim_stats.hpp"
#include "rtgs/platform/timeline.hpp"

namespace rtgs::modules {

template <class T>
class Fifo {
 public:
  struct Stats {
    uint64_t writes = 0;
    uint64_t max_level = 0;
    uint64_t full_stalls = 0;      ///< writes that found the FIFO full
    sc_core::sc_time write_stall;  ///< writers blocked on a full FIFO (summed)
    sc_core::sc_time read_wait;    ///< readers blocked on an empty FIFO (summed)
  };

  explicit Fifo(std::string name, size_t capacity = 1) : name_(std::move(name)), cap_(capacity ? capacity : 1) {}
  Fifo(const Fifo&) = delete;
  Fifo& operator=(const Fifo&) = delete;

  const std::string& name() const { return name_; }
  size_t capacity() const { return cap_; }
  void set_capacity(size_t c) { cap_ = c ? c : 1; }
  /// Wake `e` instead of this FIFO's own event when an item arrives (a reader with several inputs).
  void set_reader_event(sc_core::sc_event* e) { data_ev_ = e ? e : &own_data_ev_; }
  const sc_core::sc_event& data_event() const { return *data_ev_; }

  bool empty() const { return q_.empty(); }
  size_t level() const { return level_; }
  const T& front() const { return q_.front().value; }

  /// Blocks (SC_THREAD) while the item does not fit; an item heavier than the capacity is
  /// admitted once the FIFO is empty.
  void write(T v, size_t weight = 1) {
    if (weight == 0) weight = 1;
    if (level_ + weight > cap_ && !q_.empty()) {
      ++stats_.full_stalls;
      const sc_core::sc_time t0 = sc_core::sc_time_stamp();
      while (level_ + weight > cap_ && !q_.empty()) platform::sim_wait(not_full_);
      stats_.write_stall += sc_core::sc_time_stamp() - t0;
    }
    q_.push_back({std::move(v), weight});
    level_ += weight;
    traced_level = uint32_t(level_);
    timeline_level();
    ++stats_.writes;
    if (level_ > stats_.max_level) stats_.max_level = level_;
    data_ev_->notify();
  }
  /// Blocks (SC_THREAD) until an item of `weight` fits (a producer that must know when it can
  /// hand over before it computes what it hands over); returns how long it waited.
  sc_core::sc_time wait_room(size_t weight = 1) {
    if (weight == 0) weight = 1;
    const sc_core::sc_time t0 = sc_core::sc_time_stamp();
    if (level_ + weight > cap_ && !q_.empty()) {
      ++stats_.full_stalls;
      while (level_ + weight > cap_ && !q_.empty()) platform::sim_wait(not_full_);
      stats_.write_stall += sc_core::sc_time_stamp() - t0;
    }
    return sc_core::sc_time_stamp() - t0;
  }
  /// Blocks (SC_THREAD) while empty.
  T read() {
    if (q_.empty()) {
      const sc_core::sc_time t0 = sc_core::sc_time_stamp();
      while (q_.empty()) platform::sim_wait(*data_ev_);
      stats_.read_wait += sc_core::sc_time_stamp() - t0;
    }
    return pop();
  }
  /// Non-blocking: the caller checked !empty().
  T pop() {
    Item it = std::move(q_.front());
    q_.pop_front();
    level_ -= it.weight;
    traced_level = uint32_t(level_);
    timeline_level();
    not_full_.notify();
    return std::move(it.value);
  }

  const Stats& stats() const { return stats_; }
  /// The level as a plain variable for sc_trace (written on every change).
  uint32_t traced_level = 0;

 private:
  /// The level as a timeline counter (when one is recording).
  void timeline_level() {
    if (cap_ <= 1) return;  // a one-deep hand-off: its level is the units' busy state (slices)
    if (platform::Timeline* tl = platform::timeline_recording()) {
      if (tl_owner_ != tl) {
        tl_owner_ = tl;
        tl_name_ = tl->intern(name_);
        tl_track_ = tl->track("RTGS accelerator", "FIFO levels", 900);
      }
      tl_sampler_.sample(*tl, tl_track_, tl_name_, sc_core::sc_time_stamp(), double(level_));
    }
  }
  struct Item {
    T value;
    size_t weight;
  };
  std::string name_;
  size_t cap_;
  size_t level_ = 0;
  std::deque<Item> q_;
  sc_core::sc_event own_data_ev_, not_full_;
  sc_core::sc_event* data_ev_ = &own_data_ev_;
  Stats stats_;
  platform::Timeline* tl_owner_ = nullptr;
  const char* tl_name_ = nullptr;
  uint32_t tl_track_ = 0;
  platform::LevelSampler tl_sampler_;
};

}  // namespace rtgs::modules

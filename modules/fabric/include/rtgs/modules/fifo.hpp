// Bounded FIFO between two RTGS units (the hand-off channel of the unit graph). A token takes
// its slot when the producer writes it and keeps it until the consumer takes it; a full FIFO
// suspends its writer and an empty one its reader, in simulated time (both counted, and the
// units' Activity records the wait). A delayed write (a pipeline's depth between the
// producer's last stage and its output) takes the slot now and makes the token visible to the
// reader only `delay` later: no reader ever sees a token before its data exist. The level is a
// plain variable the VCD tracer samples. Capacity is in weight units (every queue of the unit
// graph writes weight 1). Several writers may share a FIFO; several FIFOs may share their
// reader's wake-up event (a unit with many inputs waits on one event, see next_visible()).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <utility>

#include <systemc>

#include "rtgs/modules/activity.hpp"
#include "rtgs/platform/sim_stats.hpp"
#include "rtgs/platform/timed_value.hpp"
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
    sc_core::sc_time read_wait;    ///< readers blocked on an empty FIFO or a token not yet visible (summed)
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
  /// A token the reader may take now (there is one and its data exist).
  bool ready() const { return !q_.empty() && q_.front().visible <= sc_core::sc_time_stamp(); }
  /// When the head token becomes visible (SC_ZERO_TIME if it is; max time when empty).
  sc_core::sc_time next_visible() const { return q_.empty() ? sc_core::sc_max_time() : q_.front().visible; }
  const T& front() const { return q_.front().value; }

  /// Blocks (SC_THREAD) while the item does not fit (`who` records the wait as an output
  /// stall); an item heavier than the capacity is admitted once the FIFO is empty.
  void write(T v, Activity* who = nullptr, size_t weight = 1) { write_delayed(std::move(v), sc_core::SC_ZERO_TIME, who, weight); }
  /// The same, the token visible to the reader `delay` after now (its slot is taken now).
  void write_delayed(T v, const sc_core::sc_time& delay, Activity* who = nullptr, size_t weight = 1) {
    wait_room(weight, who);
    const sc_core::sc_time visible = sc_core::sc_time_stamp() + delay;
    q_.push_back({std::move(v), weight, visible});
    level_ += weight;
    note_level();
    timeline_level();
    ++stats_.writes;
    if (level_ > stats_.max_level) stats_.max_level = level_;
    if (delay == sc_core::SC_ZERO_TIME) data_ev_->notify();
    else data_ev_->notify(delay);  // (a shared event keeps its earliest notification: see next_visible())
  }
  /// Blocks (SC_THREAD) until an item of `weight` fits (a producer that must know when it can
  /// hand over before it computes what it hands over); returns how long it waited.
  sc_core::sc_time wait_room(size_t weight = 1, Activity* who = nullptr) {
    if (weight == 0) weight = 1;
    const sc_core::sc_time t0 = sc_core::sc_time_stamp();
    if (level_ + weight > cap_ && !q_.empty()) {
      ++stats_.full_stalls;
      ActivityScope scope(who, Activity::kOutput);
      while (level_ + weight > cap_ && !q_.empty()) platform::sim_wait(not_full_);
      stats_.write_stall += sc_core::sc_time_stamp() - t0;
    }
    return sc_core::sc_time_stamp() - t0;
  }
  /// Blocks (SC_THREAD) until a token is there and visible (`who` records the wait as `as`:
  /// starved by default).
  T read(Activity* who = nullptr, Activity::State as = Activity::kInput) {
    if (!ready()) {
      const sc_core::sc_time t0 = sc_core::sc_time_stamp();
      ActivityScope scope(who, as);
      while (!ready()) {
        if (q_.empty()) platform::sim_wait(*data_ev_);
        else platform::sim_wait(q_.front().visible - sc_core::sc_time_stamp());
      }
      stats_.read_wait += sc_core::sc_time_stamp() - t0;
    }
    return pop();
  }
  /// Non-blocking: the caller checked ready().
  T pop() {
    Item it = std::move(q_.front());
    q_.pop_front();
    level_ -= it.weight;
    note_level();
    timeline_level();
    not_full_.notify();
    return std::move(it.value);
  }

  const Stats& stats() const { return stats_; }
  /// The level as a plain variable for sc_trace (written on every change; after trace_peaks()
  /// the highest level of each time step).
  uint32_t traced_level = 0;
  /// For the VCD: hand-offs often come and go within one time step, which a sampled level
  /// never shows. From now on traced_level holds the highest level of the time step and falls
  /// to the level 1 ps later (a pulse in the waveform). Only the VCD writer calls it (one
  /// method process per traced FIFO); the model is unchanged.
  void trace_peaks() {
    if (peak_ev_) return;
    peak_ev_ = std::make_unique<sc_core::sc_event>();
    platform::spawn_on(*peak_ev_, [this] { traced_level = uint32_t(level_); }, "fifo_peak");
  }

 private:
  void note_level() {
    if (!peak_ev_) {
      traced_level = uint32_t(level_);
      return;
    }
    const sc_core::sc_time now = sc_core::sc_time_stamp();
    if (now != peak_stamp_ || uint32_t(level_) > traced_level) traced_level = uint32_t(level_);
    peak_stamp_ = now;
    if (traced_level != uint32_t(level_)) peak_ev_->notify(sc_core::sc_time(1, sc_core::SC_PS));
  }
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
    sc_core::sc_time visible;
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
  std::unique_ptr<sc_core::sc_event> peak_ev_;  // trace_peaks(): the fall after a step's peak
  sc_core::sc_time peak_stamp_ = sc_core::sc_max_time();
};

/// A reader with several input FIFOs sharing one wake-up event: blocks until one of them has a
/// visible token (a new arrival, or the earliest not-yet-visible head becoming visible);
/// `who` records the wait as starved. FifoPtrRange: a range of Fifo<T>* (or unique_ptrs).
template <class Range>
void wait_any_ready(const Range& fifos, const sc_core::sc_event& ev, Activity* who = nullptr) {
  auto any_ready = [&] {
    for (const auto& f : fifos)
      if (f->ready()) return true;
    return false;
  };
  if (any_ready()) return;
  ActivityScope scope(who, Activity::kInput);
  while (!any_ready()) {
    sc_core::sc_time next = sc_core::sc_max_time();
    for (const auto& f : fifos) next = std::min(next, f->next_visible());
    if (next == sc_core::sc_max_time()) platform::sim_wait(ev);
    else platform::sim_wait(next - sc_core::sc_time_stamp(), ev);
  }
}

}  // namespace rtgs::modules

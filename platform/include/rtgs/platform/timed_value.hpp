// A traced value whose changes land at their own simulated times. A temporally decoupled
// thread runs ahead of SystemC's time (its local time); a plain variable it sets would show in
// the VCD at SystemC's time, or not at all when it is set and reset within one quantum. Once
// enabled (by the VCD writer), set(v, at) makes `value` change at `at`. Not enabled: set() only
// stores the value and costs nothing more.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <utility>

#include <systemc>

namespace rtgs::platform {

/// A method process that runs `fn` whenever `ev` fires (not at start): for the VCD writer's
/// helpers, which exist only when a waveform is asked for.
template <class Fn>
void spawn_on(const sc_core::sc_event& ev, Fn fn, const char* what) {
  sc_core::sc_spawn_options o;
  o.spawn_method();
  o.dont_initialize();
  o.set_sensitivity(&ev);
  sc_core::sc_spawn(std::move(fn), sc_core::sc_gen_unique_name(what), &o);
}

class TimedValue {
 public:
  uint32_t value = 0;  ///< what sc_trace samples

  void enable() {
    if (ev_) return;
    ev_ = std::make_unique<sc_core::sc_event>();
    spawn_on(*ev_, [this] { apply(); }, "timed_value");
  }
  /// `value` becomes v at `at` (times of one writer never go back).
  void set(uint32_t v, const sc_core::sc_time& at) {
    if (!ev_) {
      value = v;
      return;
    }
    q_.emplace_back(at, v);
    if (q_.size() == 1) schedule();
  }

 private:
  void schedule() {
    const sc_core::sc_time now = sc_core::sc_time_stamp();
    ev_->notify(q_.front().first > now ? q_.front().first - now : sc_core::SC_ZERO_TIME);
  }
  void apply() {
    const sc_core::sc_time now = sc_core::sc_time_stamp();
    while (!q_.empty() && q_.front().first <= now) {
      value = q_.front().second;
      q_.pop_front();
    }
    if (!q_.empty()) schedule();
  }
  std::unique_ptr<sc_core::sc_event> ev_;
  std::deque<std::pair<sc_core::sc_time, uint32_t>> q_;
};

}  // namespace rtgs::platform

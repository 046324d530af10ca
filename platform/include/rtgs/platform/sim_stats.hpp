// Counters of what the simulation itself costs (report.json host): thread suspensions of our
// SystemC processes (each a coroutine switch out and back in) and b_transport calls issued by
// our initiators. sim_wait() is sc_core::wait() that counts.
#pragma once

#include <cstdint>
#include <utility>

#include <systemc>

namespace rtgs::platform {

struct SimCounters {
  uint64_t waits = 0;         ///< thread suspensions (wait() calls, quantum-keeper syncs included)
  uint64_t transactions = 0;  ///< b_transport calls of BusMasters (gathers included)
};
inline SimCounters& sim_counters() {
  static SimCounters c;
  return c;
}

template <class... A>
inline void sim_wait(A&&... a) {
  ++sim_counters().waits;
  sc_core::wait(std::forward<A>(a)...);
}

}  // namespace rtgs::platform

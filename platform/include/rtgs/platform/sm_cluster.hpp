// SM stand-in: a CPU model for the GPU's streaming multiprocessors. It runs the firmware
// kernels the paper gives to the SMs (preprocessing, sorting, pruning, Gaussian insertion)
// as jobs in its own SC_THREAD, moves their data through its TLM socket, and spends
// simulated time from a per-kernel cost model (configuration section `sm`).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <string>

#include <systemc>

#include "rtgs/common/config.hpp"
#include "rtgs/platform/bus_master.hpp"
#include "rtgs/platform/timed_value.hpp"
#include "rtgs/platform/timeline.hpp"

namespace rtgs::platform {

class SmCluster : public sc_core::sc_module {
 public:
  using Job = std::function<void(SmCluster&)>;
  BusMaster bus;

  SmCluster(sc_core::sc_module_name name, const Config& cfg);

  /// Queue a job (a firmware kernel sequence); callable from any process.
  void launch(Job job);
  bool idle() const { return jobs_.empty() && !running_; }
  const sc_core::sc_event& idle_event() const { return idle_ev_; }

  /// Account `ns` of modelled execution time to `kernel` and advance local time.
  void compute(const std::string& kernel, double ns);
  const Config& config() const { return cfg_; }

  struct KernelStats {
    uint64_t launches = 0;
    double busy_ns = 0;
    uint32_t id = 0;  ///< 1, 2, ... in order of first launch (the VCD's sm.kernel value)
  };
  /// VCD `sm.kernel`: the kernel computing (its KernelStats::id; 0 none), at the SMs' local time.
  TimedValue traced_kernel;
  const std::map<std::string, KernelStats>& kernel_stats() const { return kstats_; }
  /// Error raised by the last job (BusError or other), empty if none.
  const std::string& last_error() const { return last_error_; }

 private:
  void thread();

  TrackRef tl_{"SM cluster (firmware)", "kernels", 0};
  const Config& cfg_;
  std::deque<Job> jobs_;
  bool running_ = false;
  sc_core::sc_event job_ev_, idle_ev_;
  std::map<std::string, KernelStats> kstats_;
  std::string last_error_;
};

}  // namespace rtgs::platform

// VCD waveform writer for the SoC: doorbell, status, frame, iteration and error code of the
// RTGS controller, the three flag buffers (sequence number and iteration), per-initiator
// memory traffic at the router, L2 hits/misses and DRAM bytes. Counters are traced by
// reference (no extra events); values are recorded whenever simulated time advances.
// `pattern` is a comma list of globs on the signal names (empty or "*": everything).
#pragma once

#include <string>
#include <vector>

#include <systemc>

namespace rtgs::soc {

class Soc;

class Tracer {
 public:
  /// Must be created after the Soc and before sc_start. `path` without ".vcd" suffix is fine.
  Tracer(Soc& soc, const std::string& path, const std::string& pattern);
  ~Tracer();
  Tracer(const Tracer&) = delete;
  Tracer& operator=(const Tracer&) = delete;

  /// Names of the traced signals (after the pattern filter).
  const std::vector<std::string>& traced() const { return traced_; }
  /// Every signal name the tracer offers.
  const std::vector<std::string>& available() const { return available_; }
  /// Register more signals (e.g. from the units); same filter applies.
  /// --vcd-fifo-peaks (process-wide, before the Tracer is made): FIFO levels show their peak
  /// within each time step as a 1 ps pulse (Fifo::trace_peaks). Off by default: those extra
  /// timed events can reorder units that wake at the same instant, so the run may then differ
  /// from one without the VCD (by a cycle on the runs measured); without them it cannot.
  static void set_fifo_peaks(bool on) { fifo_peaks_ = on; }
  /// A FIFO's level (with its peaks when set_fifo_peaks).
  template <class F>
  void add_fifo(F& fifo, const std::string& name) {
    if (fifo_peaks_ && selected(name)) fifo.trace_peaks();
    add(fifo.traced_level, name);
  }
  template <class T>
  void add(const T& object, const std::string& name) {
    available_.push_back(name);
    if (!selected(name)) return;
    sc_core::sc_trace(tf_, object, name);
    traced_.push_back(name);
  }

 private:
  bool selected(const std::string& name) const;
  static inline bool fifo_peaks_ = false;
  void write_filters();  // GTKWave translate filters for host.driver_call and sm.kernel
  Soc* soc_ = nullptr;
  std::string base_;
  sc_core::sc_trace_file* tf_ = nullptr;
  std::vector<std::string> globs_;
  std::vector<std::string> traced_, available_;
};

}  // namespace rtgs::soc

// RTGS controller: the accelerator's register block and frame sequencer. It runs one frame
// per doorbell following the paper's programming model (Sec. "Integration with GPUs"):
// poll Input_done, compute gradients on the units (Steps 3-5 via a FrameEngine), set
// gradient_ready, wait pruning_done (non-keyframes), update pose or Gaussians, repeat per
// iteration, report status. Errors (bad descriptor, bus error, flag timeout, wrong frame)
// end the frame in STATUS=ERROR with ERROR_CODE/ERROR_ADDR set.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <systemc>

#include "rtgs/common/config.hpp"
#include "rtgs/platform/bus_master.hpp"
#include "rtgs/platform/regs.hpp"
#include "rtgs/platform/timeline.hpp"
#include "rtgs/rtgs_regs.h"

namespace rtgs::modules {

/// Bytes of the pose block at POSE_ADDR (firmware::PoseBlock; the accelerator asserts they agree).
constexpr uint64_t kPoseBlockBytes = 160;

/// What the driver programmed for the frame (FRAME_* and *_ADDR registers).
struct FrameDescriptor {
  uint32_t frame_id = 0, seq = 0;
  bool keyframe = false;
  bool render_only = false;  ///< forward pass only (FRAME_FLAGS bit 1): no BP, no pruning, one iteration
  bool accumulate = false;   ///< mapping view (bit 2): add the gradients, no optimiser step
  bool init_loss = false;    ///< mapping (bit 3): initialisation loss (no exposure, no isotropic term)
  bool pose_grad = false;    ///< mapping view (bit 4): also return the view's pose gradient (pose block)
  bool prune_scores = true;  ///< tracking (bit 5 clear): the PEs write the pruning scores to the gradient buffer
  uint64_t gauss_addr = 0, image_addr = 0, grad_addr = 0, pose_addr = 0, flags_addr = 0;
  uint32_t gauss_size = 0, image_size = 0, grad_size = 0;
  uint64_t stats_addr = 0, opt_addr = 0;  ///< statistics / optimiser state blocks (0: none)
  uint32_t stats_size = 0, opt_size = 0;
  uint32_t max_iterations = 0;
  uint32_t tech = 0;
};

/// The per-iteration work of the accelerator's units. The controller owns the protocol;
/// an engine owns the computation and its modelled time (it advances `bus` time).
class FrameEngine {
 public:
  virtual ~FrameEngine() = default;
  /// After Input_done(iteration): Steps 3-5 up to the gradients, written to grad_addr.
  virtual void compute_gradients(const FrameDescriptor& d, unsigned iteration, platform::BusMaster& bus) = 0;
  /// After pruning_done (tracking) or right away (mapping): pose or Gaussian update.
  /// Returns true when the frame is finished (converged or last iteration).
  virtual bool update(const FrameDescriptor& d, unsigned iteration, platform::BusMaster& bus) = 0;
  /// The frame ended after `iterations` iterations (not called when it failed): write what
  /// software reads back (the statistics block's header and outputs).
  virtual void end_frame(const FrameDescriptor& d, unsigned iterations, platform::BusMaster& bus) {
    (void)d;
    (void)iterations;
    (void)bus;
  }
  /// Counters for PERF_* registers.
  virtual uint64_t fragments() const { return 0; }
  /// Modelled energy so far (J), for PERF_ENERGY.
  virtual double energy_joules() const { return 0; }
  /// Bytes the accelerator's traffic (its units' and the controller's) moved at the L2 and at
  /// the DRAM (PERF_L2_BYTES, PERF_DRAM_BYTES: the memory system's per-requester counts).
  virtual uint64_t l2_bytes() const { return 0; }
  virtual uint64_t dram_bytes() const { return 0; }
};

enum class DeviceState : uint32_t {
  Idle = RTGS_STATE_IDLE,
  Executing = RTGS_STATE_EXECUTING,
  WaitPruning = RTGS_STATE_WAIT_PRUNING,
  Error = RTGS_STATE_ERROR
};

class Controller : public sc_core::sc_module {
 public:
  platform::RegisterBlock regs;  // MMIO target: bind to the router
  platform::BusMaster bus;       // memory initiator (flags, descriptors): bind to the router

  // One member per register of memory_map.yaml (generated X-macro table).
#define RTGS_X(name, off, acc, reset, mask, desc) platform::Register name;
  RTGS_REGISTER_TABLE(RTGS_X)
#undef RTGS_X

  // Waveform-visible state (traced by the VCD writer).
  // Written from the controller thread and from register callbacks (bus initiators' threads).
  using Sig = sc_core::sc_signal<uint32_t, sc_core::SC_MANY_WRITERS>;
  Sig sig_status, sig_doorbell, sig_frame, sig_iter, sig_error;
  /// The interrupt line to the host CPU: high while IRQ_STATUS & IRQ_ENABLE is non-zero.
  sc_core::sc_signal<bool, sc_core::SC_MANY_WRITERS> irq;
  /// Fault injection (protocol tests): the line stays low, as if every interrupt were lost.
  void drop_interrupts(bool on) {
    drop_irq_ = on;
    update_irq();
  }

  Controller(sc_core::sc_module_name name, const Config& cfg, uint64_t dram_base, uint64_t dram_size);

  void set_engine(FrameEngine* e) { engine_ = e; }

  /// The protocol checker's findings (docs/protocol.md, "Protocol checker"): a driver or
  /// firmware that breaks the protocol, seen at the device's registers. Each is logged as a
  /// warning (the first few of each kind) and kept here (the first kMaxFindings).
  struct Finding {
    std::string kind, message;
    uint32_t frame = 0;   ///< FRAME_ID at the time
    double time_ns = 0;   ///< simulated time
  };
  static constexpr size_t kMaxFindings = 100;
  /// interrupt_storm: more STATUS / IRQ_STATUS reads than this since a doorbell, the line high.
  static constexpr uint64_t kStormReads = 10000;
  const std::vector<Finding>& findings() const { return findings_; }
  const std::map<std::string, uint64_t>& finding_counts() const { return finding_counts_; }
  /// The protocol checker's view of the flag buffers: every access the interconnect forwards
  /// to [FLAGS_ADDR, + 0x100) (the SoC's router watch).
  void observe_flags(const tlm::tlm_generic_payload& tx, int initiator);
  /// VP instrumentation (--trace-mmio): the device's own state changes and errors, as text.
  std::function<void(const std::string&)> on_state_change;
  DeviceState state() const { return DeviceState(STATUS.get()); }
  uint64_t frames_done() const { return FRAMES_DONE.get(); }

 private:
  void thread();
  void run_frame();
  platform::TrackRef tl_{"RTGS accelerator", "controller (protocol)", 0};
  void set_state(DeviceState s);
  void raise(uint32_t irq_bits);
  void update_irq();
  bool drop_irq_ = false;
  void finding(const std::string& kind, const std::string& message);
  void check_doorbell();
  std::vector<Finding> findings_;
  std::map<std::string, uint64_t> finding_counts_;
  uint32_t last_seq_ = 0;         ///< FRAME_SEQ of the last doorbell obeyed (0: none yet)
  uint32_t programmed_ = 0;       ///< descriptor address registers written since power-on (bits)
  uint64_t reads_irq_high_ = 0;   ///< STATUS / IRQ_STATUS reads since the doorbell with the line high
  bool storm_reported_ = false, stale_done_reported_ = false;
  bool payload_since_seq_[3] = {false, false, false};  ///< per flag: payload written since its last seq word
  bool error_poll_reported_ = false;                   ///< sm_waiting_after_error, once per ERROR
  void fail(uint32_t code, uint64_t addr, const std::string& why);
  bool check_range(uint64_t addr, uint64_t size, const char* what);
  FrameDescriptor latch_descriptor() const;

  const Config& cfg_;
  uint64_t dram_base_, dram_size_;
  FrameEngine* engine_ = nullptr;
  sc_core::sc_event doorbell_ev_;
  uint64_t doorbells_ = 0;
  uint64_t iterations_run_ = 0;  ///< PERF_ITERATIONS
  double cycle_ns_;
};

}  // namespace rtgs::modules
